"""The LMCP message model (generated from the MDMs by tools/gen_lmcp.py) and its codecs.

from services.messages import cmasi, read_xml, write_xml, to_json, from_json, LmcpError
from services.messages import to_binary, from_binary, LmcpBinaryError   # the LMCP wire format
"""

from services.messages import cmasi, impact, perceive, route, uxnative, uxtask, vehicles
from services.messages.lmcp_binary import LmcpBinaryError, from_binary, to_binary
from services.messages.lmcp_json import from_json, to_json
from services.messages.lmcp_xml import read_element, read_xml, write_xml
from services.messages.model import FieldSpec, LmcpEnum, LmcpError, LmcpObject
from services.messages.registry import ENUMS, STRUCTS, ancestry, subtypes

__all__ = [
    "ENUMS",
    "STRUCTS",
    "FieldSpec",
    "LmcpBinaryError",
    "LmcpEnum",
    "LmcpError",
    "LmcpObject",
    "ancestry",
    "cmasi",
    "from_binary",
    "from_json",
    "impact",
    "perceive",
    "read_element",
    "read_xml",
    "route",
    "subtypes",
    "to_binary",
    "to_json",
    "uxnative",
    "uxtask",
    "vehicles",
    "write_xml",
]
