<OperatingRegion Series="CMASI">
    <ID>100</ID>
    <KeepInAreas/>
    <KeepOutAreas>
        <int64>10</int64>
        <int64>11</int64>
    </KeepOutAreas>
</OperatingRegion>
