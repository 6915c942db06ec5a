"""Camera-to-bus connections. Each module is a pure force law (if any) plus a thin Exudyn adapter
with the same interface: `attach(mbs, bodies, params) -> Attachment` (joints.attachment).
A module may also define `stability_problems(params) -> list of lines`: the CLI refuses to run
it with such parameters unless --allow-unstable is given; `parameter_problems(params)`, why it
cannot run at all (refused, and raised as ParameterError by attach); and `FORCE_LAWS`, the
force_law values it evaluates its force law with (joints.bearing; none: it has no force law)."""
from joints import clearance, ideal, magnetic

CONNECTIONS = {"ideal": ideal, "clearance": clearance, "magnetic": magnetic}
