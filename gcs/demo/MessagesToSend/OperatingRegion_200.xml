<OperatingRegion Series="CMASI">
    <ID>200</ID>
    <KeepInAreas>
        <int64>100</int64>
    </KeepInAreas>
    <KeepOutAreas>
        <int64>101</int64>
        <int64>102</int64>
    </KeepOutAreas>
</OperatingRegion>
