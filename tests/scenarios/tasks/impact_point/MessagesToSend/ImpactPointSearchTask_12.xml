<ImpactPointSearchTask Series="IMPACT">
    <TaskID>12</TaskID>
    <Label>ridge</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchLocationID>0</SearchLocationID>
    <SearchLocation>
        <Location3D Series="CMASI">
            <Latitude>35.0635206</Latitude>
            <Longitude>-117.6153454</Longitude>
            <Altitude>0.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </SearchLocation>
    <StandoffDistance>0.0</StandoffDistance>
    <ViewAngleList/>
    <DesiredAction>
        <LoiterAction Series="CMASI">
            <AssociatedTaskList/>
            <LoiterType>Circular</LoiterType>
            <Radius>150.0</Radius>
            <Axis>0.0</Axis>
            <Length>0.0</Length>
            <Direction>Clockwise</Direction>
            <Duration>60000</Duration>
            <Airspeed>22.0</Airspeed>
            <Location>
                <Location3D Series="CMASI">
                    <Latitude>35.0635206</Latitude>
                    <Longitude>-117.6153454</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </Location>
        </LoiterAction>
    </DesiredAction>
</ImpactPointSearchTask>
