<KeepOutZone Series="CMASI">
    <ZoneID>102</ZoneID>
    <MinAltitude>0.0</MinAltitude>
    <MinAltitudeType>AGL</MinAltitudeType>
    <MaxAltitude>1000.0</MaxAltitude>
    <MaxAltitudeType>MSL</MaxAltitudeType>
    <AffectedAircraft/>
    <StartTime>0</StartTime>
    <EndTime>0</EndTime>
    <Padding>0.0</Padding>
    <Label>radio tower</Label>
    <Boundary>
        <Circle Series="CMASI">
            <CenterPoint>
                <Location3D Series="CMASI">
                    <Latitude>45.3072026</Latitude>
                    <Longitude>-121.6536668</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </CenterPoint>
            <Radius>350.0</Radius>
        </Circle>
    </Boundary>
    <ZoneType>Physical</ZoneType>
</KeepOutZone>
