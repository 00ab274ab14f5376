"""mp-gym's third robot as an embodiment plugin: a UR5e-like arm with a Schunk SDH2-like hand.

Installing this package (``pip install -e examples/mpgym_ur5e_sdh``) declares the entry point
``ur5e_sdh`` of the group ``mp_gym.embodiments``; mp-gym then lists the robot, translates ASMs
for it and registers ``BoxEmpty-Ur5eSdh-v0`` and the other task IDs. Nothing in mp-gym names it.
"""
