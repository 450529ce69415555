<GroundVehicleConfiguration Series="VEHICLES">
    <ID>61</ID>
    <Affiliation>Unknown</Affiliation>
    <EntityType/>
    <Label>UGV61</Label>
    <NominalSpeed>8.0</NominalSpeed>
    <NominalAltitude>0.0</NominalAltitude>
    <NominalAltitudeType>AGL</NominalAltitudeType>
    <PayloadConfigurationList/>
    <Info/>
    <RoadGraphID>0</RoadGraphID>
    <MinimumSpeed>0.0</MinimumSpeed>
    <MaximumSpeed>12.0</MaximumSpeed>
    <EnergyRate>0.0</EnergyRate>
</GroundVehicleConfiguration>
