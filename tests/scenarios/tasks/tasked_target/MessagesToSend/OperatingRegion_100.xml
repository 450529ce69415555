<OperatingRegion Series="CMASI">
    <ID>100</ID>
    <KeepInAreas>
        <int64>1</int64>
    </KeepInAreas>
    <KeepOutAreas>
        <int64>2</int64>
    </KeepOutAreas>
</OperatingRegion>
