import json, sys, pathlib
for f in sys.argv[1:]:
    d = json.loads(pathlib.Path(f).read_text())
    r = [round(100 * a["success_rate"], 1) for a in d["per_agent"]]
    print(f"{pathlib.Path(f).name:45s} i={d['intensity']} off={d['config']['eval']['seed_offset']} n={d['episodes']} "
          f"AUV {r} mean {100 * d['mean_success_rate']:.2f}  {d['config']['checkpoint']}")
