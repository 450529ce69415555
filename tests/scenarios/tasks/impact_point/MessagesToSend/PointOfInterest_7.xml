<PointOfInterest Series="IMPACT">
    <PointID>7</PointID>
    <Location>
        <Location3D Series="CMASI">
            <Latitude>35.0680275</Latitude>
            <Longitude>-117.578078</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Location>
    <PointAction>Created</PointAction>
    <PointLabel>hut</PointLabel>
    <BackgroundBehaviorPoint>false</BackgroundBehaviorPoint>
</PointOfInterest>
