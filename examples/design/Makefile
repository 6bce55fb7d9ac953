# The evidence of docs/design.md (issue 21): `fuzzadapt design` on four plants at 1 kHz, both control
# directions, a 3-minute tuning budget each, validated on 64 held-out draws over 120 s. Each design
# writes outputs/<plant>/designed.toml and design.md and fills its region of docs/design.md.
# Run from this folder with the project's virtual environment (or FUZZADAPT=...):
#   make docs       # the four designs, one after another (6-20 minutes each on the loaded 2-core machine)
#   make robot      # one of them
FUZZADAPT ?= ../../.venv/bin/fuzzadapt
OUT ?= outputs
DOCS ?= ../../docs/design.md
BUDGET ?= 3m
DESIGN = $(FUZZADAPT) design --dt 1e-3 --budget $(BUDGET) --workers 2 --force --docs $(DOCS)

docs: robot pendulums arm-belt arm-belt-channels flexible-joint

robot:
	uptime
	$(DESIGN) robot.toml --out $(OUT)/robot --compare robot-deadzone-tuned-1khz --compare robot-deadzone-robust-1khz

pendulums:
	uptime
	$(DESIGN) pendulums.toml --out $(OUT)/pendulums --compare pendulums-deadzone-tuned-1khz

arm-belt:
	uptime
	$(DESIGN) arm-belt.toml --out $(OUT)/arm-belt

# every sign pattern of D (8 for three channels: issue 29), with the 15-minute budget of
# docs/design.md's region (measured before `design` timed compiled runs again: docs/design.md).
arm-belt-channels:
	uptime
	$(FUZZADAPT) design --dt 1e-3 --budget 15m --workers 2 --force --docs $(DOCS) arm-belt-channels.toml --out $(OUT)/arm-belt-channels

flexible-joint:
	uptime
	$(DESIGN) flexible-joint.toml --out $(OUT)/flexible-joint

# issue 34's quadrotor attitude (three torques, limits 0.5 / 0.5 / 0.2 N m, IMU noise) on the C
# engine: from the default preset (robust-1khz: nothing passes, the preset sits at the torque
# limits) and from the gentle law's preset (smooth-1khz: every sign pattern of D, 9-minute budget).
# Not part of `docs`: docs/design.md quotes their design.md files (outputs/quadrotor*/).
quadrotor:
	uptime
	$(FUZZADAPT) design --dt 1e-3 --budget 6m --engine c --workers 2 --force quadrotor.toml --out $(OUT)/quadrotor

quadrotor-smooth:
	uptime
	$(FUZZADAPT) design --dt 1e-3 --budget 9m --engine c --workers 2 --force quadrotor-smooth.toml --out $(OUT)/quadrotor-smooth

.PHONY: docs robot pendulums arm-belt arm-belt-channels flexible-joint quadrotor quadrotor-smooth
