<LineOfInterest Series="IMPACT">
    <LineID>101</LineID>
    <Line>
        <Location3D Series="CMASI">
            <Latitude>35.0409862</Latitude>
            <Longitude>-117.632883</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.05</Latitude>
            <Longitude>-117.621922</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0545069</Latitude>
            <Longitude>-117.632883</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Line>
    <LineAction>Created</LineAction>
    <LineLabel>wadi</LineLabel>
    <BackgroundBehaviorLine>false</BackgroundBehaviorLine>
</LineOfInterest>
