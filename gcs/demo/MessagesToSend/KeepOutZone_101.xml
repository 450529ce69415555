<KeepOutZone Series="CMASI">
    <ZoneID>101</ZoneID>
    <MinAltitude>0.0</MinAltitude>
    <MinAltitudeType>AGL</MinAltitudeType>
    <MaxAltitude>1000.0</MaxAltitude>
    <MaxAltitudeType>MSL</MaxAltitudeType>
    <AffectedAircraft/>
    <StartTime>0</StartTime>
    <EndTime>0</EndTime>
    <Padding>30.0</Padding>
    <Label>lake</Label>
    <Boundary>
        <Polygon Series="CMASI">
            <BoundaryPoints>
                <Location3D Series="CMASI">
                    <Latitude>45.3144009</Latitude>
                    <Longitude>-121.6944782</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>45.3153007</Latitude>
                    <Longitude>-121.6778986</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>45.3224989</Latitude>
                    <Longitude>-121.6740725</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>45.326098</Latitude>
                    <Longitude>-121.6855507</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>45.3206993</Latitude>
                    <Longitude>-121.6970289</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </BoundaryPoints>
        </Polygon>
    </Boundary>
    <ZoneType>Physical</ZoneType>
</KeepOutZone>
