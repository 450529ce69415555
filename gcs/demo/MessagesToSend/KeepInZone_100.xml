<KeepInZone Series="CMASI">
    <ZoneID>100</ZoneID>
    <MinAltitude>0.0</MinAltitude>
    <MinAltitudeType>AGL</MinAltitudeType>
    <MaxAltitude>1000.0</MaxAltitude>
    <MaxAltitudeType>MSL</MaxAltitudeType>
    <AffectedAircraft/>
    <StartTime>0</StartTime>
    <EndTime>0</EndTime>
    <Padding>0.0</Padding>
    <Label>operating area</Label>
    <Boundary>
        <Rectangle Series="CMASI">
            <CenterPoint>
                <Location3D Series="CMASI">
                    <Latitude>45.318</Latitude>
                    <Longitude>-121.683</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </CenterPoint>
            <Width>9000.0</Width>
            <Height>8000.0</Height>
            <Rotation>0.0</Rotation>
        </Rectangle>
    </Boundary>
</KeepInZone>
