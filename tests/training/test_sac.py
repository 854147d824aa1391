"""Per-agent discrete SAC: the stacked computation equals the per-agent loop; a step lowers the critic loss."""

import math

import pytest
import torch

from auv_torchrl.agents.networks import StackedAgentNet, agents_channels_last
from auv_torchrl.agents.sac import NetSpec, SACAgents
from auv_torchrl.bench.reference import LoopAgentNet, LoopSACAgents

HP = dict(lr=1e-3, gamma=0.98, tau=0.05, alpha_init=0.5, target_entropy=None)


@pytest.fixture(scope="module")
def rollout():
    """A real env rollout (random moves) reshaped as a replay batch [B]."""
    from auv_torchrl.envs import make_env

    env = make_env(["env.camera.size=16", "env.max_steps=30"], seed=3)
    td = env.rollout(40, break_when_any_done=False)
    env.close()
    return td


def test_stacked_net_equals_loop_net():
    torch.manual_seed(0)
    stacked = StackedAgentNet(3, 32)
    loop = LoopAgentNet(3, 32).copy_from(stacked)
    px = torch.randint(0, 256, (7, 3, 3, 32, 32), dtype=torch.uint8)
    vec = [torch.randn(7, 3, 3) for _ in range(3)]
    a, b = stacked(px, *vec), loop(px, *vec)
    assert a.shape == (7, 3, 6)
    torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-5)
    # agents really have their own parameters
    assert not torch.allclose(a[:, 0], a[:, 1])
    # unbatched (the collector's actor) and [T, B] leading dims give the same rows
    torch.testing.assert_close(stacked(px[2], *(v[2] for v in vec)), a[2], rtol=1e-5, atol=1e-5)
    two = stacked(px.view(1, 7, 3, 3, 32, 32), *(v.view(1, 7, 3, 3) for v in vec))
    torch.testing.assert_close(two[0], a, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("shape", [(3, 3, 8, 8), (5, 3, 3, 8, 8), (2, 5, 3, 3, 8, 8)])
def test_agents_channels_last_layout(shape):
    """Same values and shape; in memory the agents' channels are innermost (what the grouped conv wants)."""
    x = torch.randint(0, 256, shape, dtype=torch.uint8)
    y = agents_channels_last(x)
    assert y.shape == x.shape and torch.equal(x, y)
    n, c, h, w = shape[-4:]
    assert y.stride()[-4:] == (c, 1, w * n * c, n * c)


def test_grouped_forward_equals_torchrl_vmapped_modules():
    """The default grouped convolutions compute what vmapping torchrl's MultiAgentConvNet / MLP computes:
    values and parameter gradients, for a batch, one observation and [T, B] leading dims."""
    torch.manual_seed(0)
    net = StackedAgentNet(3, 16)
    px = torch.randint(0, 256, (4, 3, 3, 16, 16), dtype=torch.uint8)
    vec = [torch.randn(4, 3, 3) for _ in range(3)]
    grads = []
    for grouped in (True, False):
        net.grouped = grouped
        net.zero_grad()
        out = net(px, *vec)
        (out * torch.linspace(-1, 1, out.numel()).view(out.shape)).sum().backward()
        grads.append({k: p.grad.clone() for k, p in net.named_parameters()})
        outs = (
            out,
            net(px[1], *(v[1] for v in vec)),
            net(px.view(2, 2, 3, 3, 16, 16), *(v.view(2, 2, 3, 3) for v in vec)),
        )
        if grouped:
            ref = outs
        else:
            for a, b in zip(ref, outs, strict=True):
                torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
    assert ref[1].shape == (3, 6) and ref[2].shape == (2, 2, 3, 6)
    assert grads[0].keys() == grads[1].keys() and len(grads[0]) == 12
    for k in grads[0]:
        torch.testing.assert_close(grads[0][k], grads[1][k], rtol=1e-4, atol=1e-6)


def test_grouped_twin_critics_equal_torchrl_vmap(rollout):
    """The loss runs both critics as one grouped computation over their stacked parameters: the same action
    values and gradients as torchrl's vmap of the critic module over those parameters."""
    from torchrl.objectives.utils import _vmap_func

    torch.manual_seed(6)
    agents = SACAgents(NetSpec(image_size=16), **HP)
    loss = agents.loss
    td = rollout.select(*loss.qvalue_network.in_keys)
    params = [p for p in loss.qvalue_network_params.values(True, True) if p.requires_grad]
    key = ("agents", "action_value")
    grouped = loss._vmap_qnetworkN0(td, loss.qvalue_network_params).get(key)
    g_grouped = torch.autograd.grad(grouped.square().sum(), params)
    net = loss.qvalue_network.module
    net.grouped = False
    vmapped = loss._vmap_qnetworkN0(td, loss.qvalue_network_params).get(key)  # now torchrl's own vmap
    torch.testing.assert_close(
        vmapped, _vmap_func(loss.qvalue_network, (None, 0))(td, loss.qvalue_network_params).get(key)
    )
    g_vmapped = torch.autograd.grad(vmapped.square().sum(), params)
    assert grouped.shape == (2, *rollout.batch_size, 3, 6)
    torch.testing.assert_close(grouped, vmapped, rtol=1e-5, atol=1e-6)
    assert not torch.allclose(grouped[0], grouped[1])  # two critics, each its own parameters
    assert len(params) == 12
    for a, b in zip(g_grouped, g_vmapped, strict=True):
        torch.testing.assert_close(a, b, rtol=1e-4, atol=1e-6)


def test_reuse_pixels_converts_each_tensor_once_inside_its_scope_only():
    from auv_torchrl.agents.networks import _float_pixels, _pixel_scope, reuse_pixels

    px = torch.randint(0, 256, (5, 3, 3, 8, 8), dtype=torch.uint8)
    ref = (px.float() / 255).reshape(5, 9, 8, 8)
    outside = _float_pixels(px)
    torch.testing.assert_close(outside, ref, rtol=0, atol=0)
    assert outside.is_contiguous(memory_format=torch.channels_last)
    assert _float_pixels(px) is not outside  # nothing kept outside a scope
    with reuse_pixels():
        a = _float_pixels(px)
        with reuse_pixels():
            assert _float_pixels(px) is a  # nested scopes share the outer one
        other = px.clone()
        b = _float_pixels(other)
        assert _float_pixels(px) is a and _float_pixels(other) is b and b is not a
        torch.testing.assert_close(a, ref, rtol=0, atol=0)
    assert _pixel_scope[0] is None
    assert _float_pixels(px) is not a


def test_stacked_losses_and_updates_equal_per_agent_loop(rollout):
    torch.manual_seed(1)
    spec = NetSpec(image_size=16)
    stacked = SACAgents(spec, **HP)
    with torch.no_grad():
        stacked.loss.log_alpha.copy_(torch.tensor([[0.2], [-0.7], [0.4]]))  # distinct temperatures
    loop = LoopSACAgents(spec, **HP).copy_from(stacked)
    res = stacked.losses(rollout)
    for i in range(3):
        ref = loop.losses(rollout, i)
        for k, v in ref.items():
            torch.testing.assert_close(res[k][i], v, rtol=1e-4, atol=1e-5)
    stacked.update(rollout)
    loop.update(rollout)
    res = stacked.losses(rollout)
    for i in range(3):
        ref = loop.losses(rollout, i)
        for k, v in ref.items():
            torch.testing.assert_close(res[k][i], v, rtol=1e-3, atol=1e-4)
        torch.testing.assert_close(
            stacked.loss.log_alpha[i, 0], loop.losses_[i].log_alpha, rtol=1e-5, atol=1e-6
        )


def _loop_params(loop: LoopSACAgents, i: int) -> dict[str, torch.Tensor]:
    loss = loop.losses_[i]
    out = {"log_alpha": loss.log_alpha.detach().reshape(1)}
    for name in ("actor_network_params", "qvalue_network_params", "target_qvalue_network_params"):
        for k, v in getattr(loss, name).flatten_keys().items():
            if "vec_scale" not in k:
                out[f"{name}.{k}"] = v.detach()
    return out


def test_stacked_training_tracks_per_agent_loop_over_many_updates(rollout):
    """30 updates on distinct batches: every agent's actor, critics, target critics and temperature stay with
    the loop's within float noise (a drift bug, e.g. in the target update or a fused bias, would not)."""
    torch.manual_seed(2)
    hp = {**HP, "tau": 0.2}  # a fast target update, so the targets move measurably in 30 updates
    stacked = SACAgents(NetSpec(image_size=16), **hp)
    loop = LoopSACAgents(NetSpec(image_size=16), **hp).copy_from(stacked)
    start = [{k: v.clone() for k, v in _loop_params(loop, i).items()} for i in range(3)]
    g = torch.Generator().manual_seed(0)
    for _ in range(30):
        batch = rollout[torch.randint(0, rollout.shape[0], (32,), generator=g)]
        stacked.update(batch)
        loop.update(batch)
    now = LoopSACAgents(NetSpec(image_size=16), **hp).copy_from(stacked)
    for i in range(3):
        ours, ref = _loop_params(now, i), _loop_params(loop, i)
        assert ours.keys() == ref.keys()
        for k, v in ref.items():
            moved = (v - start[i][k]).abs().max()
            assert moved > 1e-4, (i, k)  # it trained
            assert (ours[k] - v).abs().max() <= 1e-3 * moved + 1e-6, (i, k)


def test_critics_run_once_over_the_observations_with_the_same_bits(rollout):
    """PerAgentDiscreteSACLoss.forward reuses qvalue_loss's critic values in actor_loss: the same losses and
    parameters, bit for bit, as DiscreteSACLoss.forward over three updates, with one vmapped critic call less."""
    import types

    from torchrl.objectives import DiscreteSACLoss

    torch.manual_seed(5)
    ours = SACAgents(NetSpec(image_size=16), **HP)
    torch.manual_seed(5)
    stock = SACAgents(NetSpec(image_size=16), **HP)
    stock.loss.forward = types.MethodType(DiscreteSACLoss.forward, stock.loss)  # torchrl's own forward
    calls = {}
    for name, agents in (("ours", ours), ("stock", stock)):
        vmapped = agents.loss._vmap_qnetworkN0

        def counted(*a, _f=vmapped, _n=name):
            calls[_n] = calls.get(_n, 0) + 1
            return _f(*a)

        agents.loss._vmap_qnetworkN0 = counted
    for _ in range(3):
        a, b = ours.update(rollout), stock.update(rollout)
        for k in a:
            assert torch.equal(a[k], b[k]), k
    assert calls == {"ours": 6, "stock": 9}  # target, online (and stock's detached repeat) per update
    ps, pt = dict(ours.loss.named_parameters()), dict(stock.loss.named_parameters())
    assert all(torch.equal(ps[k], pt[k]) for k in pt)
    assert not torch.equal(ps["log_alpha"], torch.full_like(ps["log_alpha"], math.log(0.5)))  # it learned


def test_loss_step_lowers_critic_loss_on_fixed_batch(rollout):
    torch.manual_seed(2)
    agents = SACAgents(NetSpec(image_size=16), **HP)
    before = agents.losses(rollout)["loss_qvalue"].detach()
    for _ in range(3):
        agents.update(rollout)
    after = agents.losses(rollout)["loss_qvalue"].detach()
    assert (after < before).all(), (before, after)


def test_critic_only_update_keeps_actors_and_temperatures(rollout):
    """update(actor=False), algo.critic_warmup_updates' step: critics learn, actors and alphas stay exactly."""
    torch.manual_seed(4)
    agents = SACAgents(NetSpec(image_size=16), **HP)
    loss = agents.loss
    actor0 = [p.detach().clone() for p in loss.actor_network_params.values(True, True)]
    critic0 = [p.detach().clone() for p in loss.qvalue_network_params.values(True, True)]
    alpha0 = loss.log_alpha.detach().clone()
    before = agents.losses(rollout)["loss_qvalue"].detach()
    critic_only = agents.losses(rollout, actor=False)
    assert set(critic_only) == {"loss_qvalue", "alpha"}  # no actor forward pass
    torch.testing.assert_close(critic_only["loss_qvalue"].detach(), before, rtol=0, atol=0)
    for _ in range(3):
        agents.update(rollout, actor=False)
    assert all(
        torch.equal(a, b) for a, b in zip(actor0, loss.actor_network_params.values(True, True), strict=True)
    )
    assert torch.equal(alpha0, loss.log_alpha.detach())
    assert any(
        not torch.equal(a, b)
        for a, b in zip(critic0, loss.qvalue_network_params.values(True, True), strict=True)
    )
    assert (agents.losses(rollout)["loss_qvalue"].detach() < before).all()
    agents.update(rollout)  # and a full step moves the actors again
    assert any(
        not torch.equal(a, b)
        for a, b in zip(actor0, loss.actor_network_params.values(True, True), strict=True)
    )


def test_rows_of_done_agents_are_not_learned_from(rollout):
    torch.manual_seed(3)
    agents = SACAgents(NetSpec(image_size=16), **HP)
    batch = rollout.clone()
    alive = batch.get(("agents", "alive")).clone()
    alive[:, 1] = False  # agent 1 never alive: its losses vanish and its params get no gradient
    alive[::2, 0] = False
    batch.set(("agents", "alive"), alive)
    res = agents.losses(batch)
    assert float(res["loss_qvalue"][1].detach()) == 0.0 and float(res["loss_actor"][1].detach()) == 0.0
    # garbage in masked rows changes nothing
    noisy = batch.clone()
    noisy.get(("next", "agents", "reward"))[::2, 0] += 1000.0
    torch.testing.assert_close(agents.losses(noisy)["loss_qvalue"], res["loss_qvalue"])


def test_paper_target_entropy_drives_alpha_to_floor(rollout):
    from auv_torchrl.agents.sac import masked_agent_mean

    agents = SACAgents(
        NetSpec(image_size=16),
        lr=0.05,
        gamma=0.98,
        tau=0.05,
        alpha_init=1.0,
        target_entropy=-6.0,
        min_alpha=1e-3,
    )
    agents.update(rollout)
    with torch.no_grad():
        dist = agents.actor.get_dist(rollout.clone(False))
        log_prob = (dist.probs * dist.logits).sum(-1)  # -entropy per row and agent, as in DiscreteSACLoss
    mask = rollout.get(("agents", "alive")).squeeze(-1)
    for _ in range(300):  # the temperature's own update, on the actor's entropy
        loss = masked_agent_mean(agents.loss._alpha_loss(log_prob), mask).sum()
        agents.optim_alpha.zero_grad()
        loss.backward()
        agents.optim_alpha.step()
    alpha = agents.loss._alpha.reshape(-1)
    # entropy of a 6-way categorical is >= 0 > -6: the temperature gradient never changes sign
    assert (alpha <= 1e-3 * 1.0001).all(), alpha


def test_front_bias_prior_and_height_scale():
    """algo.front_bias raises every actor's initial `front` logit (in the parameters the loss trains); the
    position input scales z by height_scale and x, y by position_scale."""
    torch.manual_seed(0)
    spec = NetSpec(image_size=16, height_scale=0.5)
    plain = SACAgents(spec, **HP)
    torch.manual_seed(0)
    biased = SACAgents(spec, **HP, front_bias=2.0)
    px = torch.randint(0, 256, (5, 3, 3, 16, 16), dtype=torch.uint8)
    vec = [torch.randn(5, 3, 3) for _ in range(3)]
    la = plain.actor.module[0].module(px, *vec)
    lb = biased.actor.module[0].module(px, *vec)
    torch.testing.assert_close(lb[..., 4] - la[..., 4], torch.full_like(la[..., 4], 2.0))
    torch.testing.assert_close(lb[..., :4], la[..., :4])
    key = "module.0.module.mlp.params.4.bias"
    diff = (
        biased.loss.actor_network_params.flatten_keys()[key]
        - plain.loss.actor_network_params.flatten_keys()[key]
    )
    torch.testing.assert_close(diff[:, 4], torch.full((3,), 2.0))
    scale = plain.actor.module[0].module.inputs.vec_scale
    torch.testing.assert_close(scale[3:6], torch.tensor([0.02, 0.02, 0.5]))


def test_actor_ema_averages_the_learners_actors_and_leaves_learning_alone(rollout):
    """algo.actor_ema: eval_actor is the moving average of the learner's actor after each full update (not
    after a critics-only one); the learner's own weights are those of a run without it."""
    torch.manual_seed(6)
    plain = SACAgents(NetSpec(image_size=16), **HP)
    torch.manual_seed(6)
    agents = SACAgents(NetSpec(image_size=16), **HP, actor_ema=0.75)
    assert plain.eval_actor is plain.actor and agents.eval_actor is agents.avg_actor
    want = [p.detach().clone() for p in agents.actor.parameters()]
    agents.update(rollout, actor=False)  # critics only: the actors and their average stay
    plain.update(rollout, actor=False)
    for _ in range(3):
        torch.manual_seed(7)
        agents.update(rollout)
        torch.manual_seed(7)
        plain.update(rollout)
        want = [0.75 * w + 0.25 * p.detach() for w, p in zip(want, agents.actor.parameters(), strict=True)]
    for w, avg, p, q in zip(
        want, agents.avg_actor.parameters(), agents.actor.parameters(), plain.actor.parameters(), strict=True
    ):
        torch.testing.assert_close(avg, w)
        assert torch.equal(p, q)  # the learner's trajectory is the same
    assert any(
        not torch.equal(a, p)
        for a, p in zip(agents.avg_actor.parameters(), agents.actor.parameters(), strict=True)
    )


def test_a_checkpoint_without_an_average_starts_it_from_its_actors():
    """fit_state: a run with actor_ema warm-started from one without starts its average at that run's actors;
    the other way round the average is left out (the learner's actors go on)."""
    torch.manual_seed(8)
    plain = SACAgents(NetSpec(image_size=16), **HP)
    torch.manual_seed(9)
    agents = SACAgents(NetSpec(image_size=16), **HP, actor_ema=0.99)
    agents.load_state_dict(agents.fit_state(plain.state_dict()))
    for a, b, c in zip(
        agents.avg_actor.parameters(), agents.actor.parameters(), plain.actor.parameters(), strict=True
    ):
        assert torch.equal(a, c) and torch.equal(b, c)
    again = SACAgents(NetSpec(image_size=16), **HP)
    again.load_state_dict(again.fit_state(agents.state_dict()))  # strict: no avg_actor keys left
    with pytest.raises(RuntimeError, match="avg_actor"):
        again.load_state_dict(agents.state_dict())


def test_a_warm_start_keeps_its_own_loss_settings():
    """fit_state: the checkpoint's networks and temperatures, this config's target entropy, temperature bounds
    and gamma (torchrl keeps them as loss buffers, which load_state_dict would overwrite)."""
    torch.manual_seed(10)
    stage = SACAgents(NetSpec(image_size=16), **HP)
    warm_hp = {**HP, "gamma": 0.9, "target_entropy": 0.3}
    warm = SACAgents(NetSpec(image_size=16), **warm_hp, min_alpha=1e-3, max_alpha=2.0)
    warm.load_state_dict(warm.fit_state(stage.state_dict()))
    assert warm.loss.target_entropy.item() == pytest.approx(0.3)
    assert warm.loss.min_log_alpha.item() == pytest.approx(math.log(1e-3))
    assert warm.loss.max_log_alpha.item() == pytest.approx(math.log(2.0))
    assert warm.loss.value_estimator.gamma.item() == pytest.approx(0.9)
    assert stage.loss.target_entropy.item() != pytest.approx(0.3)
    assert torch.equal(warm.loss.log_alpha, stage.loss.log_alpha)
    for a, b in zip(warm.actor.parameters(), stage.actor.parameters(), strict=True):
        assert torch.equal(a, b)
