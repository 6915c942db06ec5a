"""Camera-to-bus connections. Each module is a pure force law (if any) plus a thin Exudyn adapter
with the same interface: `attach(mbs, bodies, params) -> Attachment` (joints.attachment).
A module may also define `stability_problems(params) -> list of lines`: the CLI refuses to run
it with such parameters unless --allow-unstable is given."""
from joints import clearance, ideal, magnetic

CONNECTIONS = {"ideal": ideal, "clearance": clearance, "magnetic": magnetic}
