<LineOfInterest Series="IMPACT">
    <LineID>8</LineID>
    <Line>
        <Location3D Series="CMASI">
            <Latitude>35.0409862</Latitude>
            <Longitude>-117.6383635</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.05</Latitude>
            <Longitude>-117.6274025</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0635206</Latitude>
            <Longitude>-117.6164415</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Line>
    <LineAction>Created</LineAction>
    <LineLabel>road</LineLabel>
    <BackgroundBehaviorLine>false</BackgroundBehaviorLine>
</LineOfInterest>
