<KeepInZone Series="CMASI">
    <ZoneID>1</ZoneID>
    <MinAltitude>0.0</MinAltitude>
    <MinAltitudeType>AGL</MinAltitudeType>
    <MaxAltitude>2000.0</MaxAltitude>
    <MaxAltitudeType>MSL</MaxAltitudeType>
    <AffectedAircraft/>
    <StartTime>0</StartTime>
    <EndTime>0</EndTime>
    <Padding>0.0</Padding>
    <Label>range</Label>
    <Boundary>
        <Rectangle Series="CMASI">
            <CenterPoint>
                <Location3D Series="CMASI">
                    <Latitude>35.05</Latitude>
                    <Longitude>-117.6</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </CenterPoint>
            <Width>14000.0</Width>
            <Height>14000.0</Height>
            <Rotation>0.0</Rotation>
        </Rectangle>
    </Boundary>
</KeepInZone>
