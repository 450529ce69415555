<KeepOutZone Series="CMASI">
    <ZoneID>2</ZoneID>
    <MinAltitude>0.0</MinAltitude>
    <MinAltitudeType>AGL</MinAltitudeType>
    <MaxAltitude>2000.0</MaxAltitude>
    <MaxAltitudeType>MSL</MaxAltitudeType>
    <AffectedAircraft/>
    <StartTime>0</StartTime>
    <EndTime>0</EndTime>
    <Padding>0.0</Padding>
    <Label>hill</Label>
    <Boundary>
        <Polygon Series="CMASI">
            <BoundaryPoints>
                <Location3D Series="CMASI">
                    <Latitude>35.0743372</Latitude>
                    <Longitude>-117.5704053</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0743372</Latitude>
                    <Longitude>-117.5638287</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0797454</Latitude>
                    <Longitude>-117.5638287</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0797454</Latitude>
                    <Longitude>-117.5704053</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </BoundaryPoints>
        </Polygon>
    </Boundary>
    <ZoneType>Physical</ZoneType>
</KeepOutZone>
