"""services/catalog.py names, for every service type, the module that registers it: a cfg that
names a service finds it without every module being imported first."""

import subprocess
import sys

from services import catalog
from services.service import SERVICE_TYPES, ServiceTypes


def test_table_matches_what_the_modules_register() -> None:
    catalog.import_all()
    registered = {name: cls.__module__ for name, cls in SERVICE_TYPES.items()}
    assert registered == catalog.MODULES


def test_lookup_imports_the_module_on_first_use() -> None:
    code = (
        "import sys\n"
        "from services.service import SERVICE_TYPES\n"
        "assert 'services.tasks.escort' not in sys.modules\n"
        "cls = SERVICE_TYPES.get('afrl.impact.EscortTask')\n"
        "assert cls.__module__ == 'services.tasks.escort', cls\n"
        "assert 'EscortTaskService' in SERVICE_TYPES\n"
        "assert 'services.tasks.cordon' not in sys.modules\n"
        "assert SERVICE_TYPES.get('NoSuchService') is None\n"
        "print('ok')\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "ok"


def test_unknown_names_stay_unknown() -> None:
    types = ServiceTypes()
    assert "NoSuchService" not in types
    assert types.get("NoSuchService", "absent") == "absent"
    assert 3 not in types
