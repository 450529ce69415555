<AreaOfInterest Series="IMPACT">
    <AreaID>9</AreaID>
    <Area>
        <Polygon Series="CMASI">
            <BoundaryPoints>
                <Location3D Series="CMASI">
                    <Latitude>35.070281</Latitude>
                    <Longitude>-117.5824624</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.070281</Latitude>
                    <Longitude>-117.5736936</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0747878</Latitude>
                    <Longitude>-117.5736936</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0747878</Latitude>
                    <Longitude>-117.5824624</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </BoundaryPoints>
        </Polygon>
    </Area>
    <AreaAction>Created</AreaAction>
    <AreaLabel>field</AreaLabel>
    <BackgroundBehaviorArea>false</BackgroundBehaviorArea>
</AreaOfInterest>
