<AreaSearchTask Series="CMASI">
    <TaskID>50</TaskID>
    <Label>field</Label>
    <EligibleEntities/>
    <RevisitRate>0.0</RevisitRate>
    <Parameters/>
    <Priority>0</Priority>
    <Required>true</Required>
    <DesiredWavelengthBands/>
    <DwellTime>0</DwellTime>
    <GroundSampleDistance>0.0</GroundSampleDistance>
    <SearchArea>
        <Polygon Series="CMASI">
            <BoundaryPoints>
                <Location3D Series="CMASI">
                    <Latitude>35.0612672</Latitude>
                    <Longitude>-117.5698573</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0612672</Latitude>
                    <Longitude>-117.5643768</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0657741</Latitude>
                    <Longitude>-117.5643768</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
                <Location3D Series="CMASI">
                    <Latitude>35.0657741</Latitude>
                    <Longitude>-117.5698573</Longitude>
                    <Altitude>0.0</Altitude>
                    <AltitudeType>MSL</AltitudeType>
                </Location3D>
            </BoundaryPoints>
        </Polygon>
    </SearchArea>
    <ViewAngleList>
        <Wedge Series="CMASI">
            <AzimuthCenterline>0.0</AzimuthCenterline>
            <VerticalCenterline>-60.0</VerticalCenterline>
            <AzimuthExtent>0.0</AzimuthExtent>
            <VerticalExtent>0.0</VerticalExtent>
        </Wedge>
    </ViewAngleList>
</AreaSearchTask>
