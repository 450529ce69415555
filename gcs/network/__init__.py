"""LMCP on the wire: framing, envelopes, the cfg's bridges and the AMASE-role server."""
