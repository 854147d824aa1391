"""The rollout fingerprint: the same config and seed give the same digest; a change to the physics shows."""

from auv_torchrl.envs.fingerprint import fingerprint, main

SMALL = ["env.camera.size=8", "env.camera.backend=raycast", "env.pipeline.length=20", "env.max_steps=30"]


def test_same_rollouts_same_digest_and_a_changed_one_differs(capsys):
    a = fingerprint(SMALL, steps=80, seed=1)
    assert a == fingerprint(SMALL, steps=80, seed=1)
    assert a[0] >= 2  # episodes ended and the env was reset
    assert fingerprint(SMALL, steps=80, seed=2)[1] != a[1]
    assert fingerprint([*SMALL, "env.auv.mass=60.0"], steps=80, seed=1)[1] != a[1]
    main(["--steps", "80", "--seed", "1", *SMALL])
    assert capsys.readouterr().out.startswith(a[1][:16])
