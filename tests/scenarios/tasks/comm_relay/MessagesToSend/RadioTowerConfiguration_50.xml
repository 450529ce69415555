<RadioTowerConfiguration Series="IMPACT">
    <ID>50</ID>
    <Affiliation>Unknown</Affiliation>
    <EntityType/>
    <Label>tower</Label>
    <NominalSpeed>0.0</NominalSpeed>
    <NominalAltitude>0.0</NominalAltitude>
    <NominalAltitudeType>AGL</NominalAltitudeType>
    <PayloadConfigurationList/>
    <Info/>
    <Position>
        <Location3D Series="CMASI">
            <Latitude>35.013945</Latitude>
            <Longitude>-117.6</Longitude>
            <Altitude>50.0</Altitude>
            <AltitudeType>MSL</AltitudeType>
        </Location3D>
    </Position>
    <Range>8000.0</Range>
    <Enabled>true</Enabled>
</RadioTowerConfiguration>
