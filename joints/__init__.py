"""Camera-to-bus connections. Each connection module (ideal, clearance, magnetic, ball) is a thin Exudyn
adapter and ends with its `CONNECTION` (joints.connection.Connection); this registry lists them.
Their pure laws live apart and import without Exudyn: contact (contact and friction), journal (a
journal in its clearance, shared with the magnetic bearing's touchdown bearing), magnetic_law, amb,
power_failure and ball_law."""
from joints import ball, clearance, ideal, magnetic

CONNECTIONS = {c.name: c for c in (ideal.CONNECTION, clearance.CONNECTION, magnetic.CONNECTION,
                                         ball.CONNECTION)}
