<PointOfInterest Series="IMPACT">
    <PointID>20</PointID>
    <Location>
        <Location3D Series="CMASI">
            <Latitude>35.0364794</Latitude>
            <Longitude>-117.5725975</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Location>
    <PointAction>Created</PointAction>
    <PointLabel>spiral</PointLabel>
    <BackgroundBehaviorPoint>false</BackgroundBehaviorPoint>
</PointOfInterest>
