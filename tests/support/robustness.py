"""What the robustness tests share: the checkout's root and the small system they break."""
from __future__ import annotations

from pathlib import Path

REPO = Path(__file__).resolve().parents[2]  # tests/support/robustness.py -> the checkout

PAIR = '''name = "pair"
step = 1e-5
stop = 0.01
output_interval = 1e-4
connections = ["J1.phi -> spring.phi_a", "J1.w -> spring.w_a", "J2.phi -> spring.phi_b", "J2.w -> spring.w_b",
               "spring.tau_a -> J1.tau_a", "spring.tau_b -> J2.tau_a", "src.tau -> J1.tau_b"]
record = ["J1.phi", "J2.phi", "J2.w", "spring.tau_a"]
[blocks.J1]
type = "Inertia"
params = { J = 2e-3 }
[blocks.J2]
type = "Inertia"
params = { J = 5e-3, phi_start = 1e-3 }
[blocks.spring]
type = "SpringDamper"
params = { c = 4e4, d = 0.3 }
[blocks.src]
type = "TorqueSource"
params = { tau0 = 1.0, A1 = 0.5, f1 = 30.0 }
'''
