"""Camera-to-bus connections. Each module is a pure force law (if any) plus a thin Exudyn adapter
with the same interface: `attach(mbs, bodies, params) -> dict of extra sensors` and
`summarize(sensor_data, params) -> dict of metrics`."""
from joints import ideal, magnetic

CONNECTIONS = {"ideal": ideal, "magnetic": magnetic}
