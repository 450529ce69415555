<ImpactPointSearchTask Series="IMPACT">
    <TaskID>11</TaskID>
    <Label>hut</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchLocationID>7</SearchLocationID>
    <SearchLocation/>
    <StandoffDistance>400.0</StandoffDistance>
    <ViewAngleList/>
    <DesiredAction/>
</ImpactPointSearchTask>
