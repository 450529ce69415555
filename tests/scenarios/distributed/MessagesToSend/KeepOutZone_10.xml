<KeepOutZone Series="CMASI">
    <ZoneID>10</ZoneID>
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
                    <Latitude>35.042789</Latitude>
                    <Longitude>-117.6306908</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.042789</Latitude>
                    <Longitude>-117.6241142</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0481972</Latitude>
                    <Longitude>-117.6241142</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0481972</Latitude>
                    <Longitude>-117.6306908</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </BoundaryPoints>
        </Polygon>
    </Boundary>
    <ZoneType>Physical</ZoneType>
</KeepOutZone>
