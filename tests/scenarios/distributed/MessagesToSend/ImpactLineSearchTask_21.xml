<ImpactLineSearchTask Series="IMPACT">
    <TaskID>21</TaskID>
    <Label>wadi</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <LineID>101</LineID>
    <ViewAngleList/>
    <UseInertialViewAngles>false</UseInertialViewAngles>
</ImpactLineSearchTask>
