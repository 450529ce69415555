<PointOfInterest Series="IMPACT">
    <PointID>21</PointID>
    <Location>
        <Location3D Series="CMASI">
            <Latitude>35.0725344</Latitude>
            <Longitude>-117.6383635</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Location>
    <PointAction>Created</PointAction>
    <PointLabel>sector</PointLabel>
    <BackgroundBehaviorPoint>false</BackgroundBehaviorPoint>
</PointOfInterest>
