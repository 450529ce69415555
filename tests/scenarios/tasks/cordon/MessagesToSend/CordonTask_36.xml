<CordonTask Series="IMPACT">
    <TaskID>36</TaskID>
    <Label>cordon</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <CordonLocation>
        <Location3D Series="CMASI">
            <Latitude>35.05</Latitude>
            <Longitude>-117.6</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </CordonLocation>
    <StandoffDistance>500.0</StandoffDistance>
</CordonTask>
