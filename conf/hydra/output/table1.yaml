# @package hydra
# Sweep dir naming of launch/table1.sh and launch/robust.sh: one sweep folder, one job folder per
# (intensity, seed) named i<intensity>_s<seed>, so a report lists its inputs readably. The scripts set
# hydra.sweep.dir (SWEEP_DIR) themselves; this default is for a plain `auv-train -m hydra/output=table1 ...`.
run:
  dir: outputs/${now:%Y-%m-%d}/${now:%H-%M-%S}
sweep:
  dir: multirun/table1/${now:%Y-%m-%d_%H-%M-%S}
  subdir: i${current.intensity}_s${seed}
