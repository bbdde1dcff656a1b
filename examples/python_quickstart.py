"""hoplab from Python in 20 lines (README, "Python"): a stability picture of the SLIP, a
periodic gait and a controller of your own, stride by stride. Run: python examples/python_quickstart.py"""
import numpy as np
import hoplab

# The apex map on a grid: one stride from every (z, vy) at theta = 0.4 (paper 2, eqs. 28-32).
z, vy = np.meshgrid(np.linspace(1.0, 2.0, 51), np.linspace(0.5, 3.2, 28), indexing="ij")
out = hoplab.apex_map("slip", z, vy, 0.4, k=36.0, c=0.0)
print(f"{(~out.fell).mean():.0%} of the grid completes a stride; falls: {sorted(set(out.fall_code[out.fell]))}")

# The periodic gaits through one apex, with their eigenvalues (eq. 37).
for g in hoplab.fixed_points("slip", z=1.02, vy=2.3):
    print(f"theta_td = {g.theta:.6f}, eigenvalues {np.round(g.eigenvalues, 4)}, stable: {g.stable}")

# A controller of your own: TD-SLIP on terrain 3, theta from the gait, alpha nudged by the apex height.
gait = hoplab.fixed_points("td-slip", z=1.3, vy=1.5)[0]
model = hoplab.Model("td-slip", c=0.96, terrain=3)
state, n = model.stride((1.3, 1.5), theta=gait.theta, alpha=gait.alpha), 1
while not state.fell and n < 20:
    state, n = model.stride(state, theta=gait.theta, alpha=gait.alpha + 0.5 * (1.3 - state.z)), n + 1
print(f"{n} strides on terrain 3, last: {state.fall_code or f'apex z = {state.z:.3f}'}")
