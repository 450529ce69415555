<LineOfInterest Series="IMPACT">
    <LineID>40</LineID>
    <Line>
        <Location3D Series="CMASI">
            <Latitude>35.0229587</Latitude>
            <Longitude>-117.654805</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0357061</Latitude>
            <Longitude>-117.6393038</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0484535</Latitude>
            <Longitude>-117.6238026</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0612009</Latitude>
            <Longitude>-117.6083014</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0739482</Latitude>
            <Longitude>-117.5928002</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
        <Location3D Series="CMASI">
            <Latitude>35.0866956</Latitude>
            <Longitude>-117.577299</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Line>
    <LineAction>Created</LineAction>
    <LineLabel>the target's road</LineLabel>
    <BackgroundBehaviorLine>false</BackgroundBehaviorLine>
</LineOfInterest>
