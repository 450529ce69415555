<AreaOfInterest Series="IMPACT">
    <AreaID>100</AreaID>
    <Area>
        <Circle Series="CMASI">
            <CenterPoint>
                <Location3D Series="CMASI">
                    <Latitude>35.0680275</Latitude>
                    <Longitude>-117.6</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </CenterPoint>
            <Radius>300.0</Radius>
        </Circle>
    </Area>
    <AreaAction>Created</AreaAction>
    <AreaLabel>crater</AreaLabel>
    <BackgroundBehaviorArea>false</BackgroundBehaviorArea>
</AreaOfInterest>
