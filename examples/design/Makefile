# The evidence of docs/design.md (issues 21 and 34): `fuzzadapt design` on the shipped example plants
# at 1 kHz, every sign pattern of D (the default), the compiled C engine, a 3-minute budget (the
# whole command's wall time; more where 3 minutes were refused, said at the target), validated on 64 held-out draws over 120 s. Each design writes
# outputs/<plant>/designed.toml and design.md and fills its region of docs/design.md.
# Run from this folder with the project's virtual environment (or FUZZADAPT=...):
#   make docs       # every design, one after another (about 45 minutes on the 2-core machine)
#   make robot      # one of them
FUZZADAPT ?= ../../.venv/bin/fuzzadapt
OUT ?= outputs
DOCS ?= ../../docs/design.md
BUDGET ?= 3m
DESIGN = $(FUZZADAPT) design --dt 1e-3 --budget $(BUDGET) --engine c --workers 2 --force --docs $(DOCS)

docs: robot pendulums arm-belt flexible-joint robot-rig quadrotor

robot:
	uptime
	$(DESIGN) robot.toml --out $(OUT)/robot --compare robot-deadzone-tuned-1khz --compare robot-deadzone-recommended-1khz

pendulums:
	uptime
	$(DESIGN) pendulums.toml --out $(OUT)/pendulums --compare pendulums-deadzone-tuned-1khz --compare pendulums-deadzone-recommended-1khz

# eight sign patterns of D: 5 minutes (3 were refused after 8 s: 245 s planned)
arm-belt:
	uptime
	$(FUZZADAPT) design --dt 1e-3 --budget 5m --engine c --workers 2 --force --docs $(DOCS) arm-belt.toml --out $(OUT)/arm-belt

flexible-joint:
	uptime
	$(DESIGN) flexible-joint.toml --out $(OUT)/flexible-joint

# positions only, encoders, torque limits: the preset rig-1khz (4 minutes: 3 were refused, 229 s planned)
robot-rig:
	uptime
	$(FUZZADAPT) design --dt 1e-3 --budget 4m --engine c --workers 2 --force --docs $(DOCS) robot-rig.toml --out $(OUT)/robot-rig --compare robot-deadzone-encoders-1khz

# issue 34's quadrotor attitude (three torques at their limits, IMU noise): the preset smooth-1khz,
# eight sign patterns of D and a larger structure: a 9-minute budget
quadrotor:
	uptime
	$(FUZZADAPT) design --dt 1e-3 --budget 9m --engine c --workers 2 --force --docs $(DOCS) quadrotor.toml --out $(OUT)/quadrotor

.PHONY: docs robot pendulums arm-belt flexible-joint robot-rig quadrotor
