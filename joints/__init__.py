"""Camera-to-bus connections. Each module is a pure force law (if any) plus a thin Exudyn adapter
with the same interface: `attach(mbs, bodies, params) -> Attachment` (joints.attachment)."""
from joints import clearance, ideal, magnetic

CONNECTIONS = {"ideal": ideal, "clearance": clearance, "magnetic": magnetic}
