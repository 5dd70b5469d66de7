"""The paper's base case: Tmax 100 N m, Tu 116 ms, Te 50 ms, EI 80 N m^2, RK4 at 1 ms, two modes.

The wrist is freed at the first negative-to-positive zero crossing of the shaft tip
deflection. Prints the head speed at impact Hv, the release time and theta_im.
"""

import math

import flexswing

result = flexswing.simulate()
if result.status is not flexswing.SwingStatus.IMPACT:
    raise SystemExit(f"the base case did not reach impact: {result.message}")

print(f"Hv           {result.head_speed_mps:.2f} m/s")
print(f"release      {result.release_time_s * 1e3:.1f} ms")
print(f"theta_im     {result.theta_im_rad:.3f} rad = {math.degrees(result.theta_im_rad):.1f} deg "
      f"(the posture condition asks for 3pi/2 = {1.5 * math.pi:.3f} rad)")
