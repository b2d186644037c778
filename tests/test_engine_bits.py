"""The engine's results, bit for bit, against digests recorded by the engine before its bending-task
speed-ups (issue 32, item 4): a change meant only to make the engine cheaper must leave every digest here
unchanged.

DIGESTS below were computed by the engine of commit 3742a24 (src/voxsim as of 266d964, before the
speed-ups), with `python tests/test_engine_bits.py` (which prints them; `--rewound` the rewound_cases()
alone). Each is the sha256 of a simulation's final
positions, final orientations, trace, largest voxel speed per step and step count, so that a single
changed bit of any of them changes it. The cases cover the bending task (config/bend.yaml's physics: held
actuation, 12 s, the later contact law) with and without the stop at rest, on the designed bars, the
reference bodies (offsets mod 1, as held offsets) and random bodies with holes, and the paper's 22-step
task under both contact laws; rewound_cases() add runs right after one of the same body (the rewound and
settled-state paths) and the environments' paths (floor and gravity, a fluid, an inclined floor). A digest that changes is a changed result: only a change that is meant to
alter results may re-record them, and it must say so.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

from softcoevo.beam import DESIGNS, designed_bar
from softcoevo.canvas import DIMS
from softcoevo.physics import PhysicsParams, simulate
from softcoevo.physics.presets import physics_params_from_config
from softcoevo.physics.refcase import load_refcase

REF_DIR = Path(__file__).resolve().parents[1].parent / "shared" / "voxelyze_ref"
REF_BODIES = ("random_p50_s2", "authors_neat_fittest", "authors_ga_fittest", "authors_hyperneat_fittest")
BEND_PHYSICS = {"preset": "paper", "contact_model": "voxelyze2", "actuation": "held", "reading": "end_rise",
                "stop_time_s": 12.0, "slow_damping_z": 0.015, "rest_speed_m_s": 1e-4, "rest_window_s": 1.0}
"""config/bend.yaml's physics section (without the stop at rest; the `rest` variants add it)."""


def random_bodies(count: int = 8, seed: int = 20261224) -> list[tuple[str, np.ndarray, np.ndarray]]:
    """Random bodies with holes (empty fractions 0.1 to 0.6) and random held offsets, from one numpy seed."""
    rng = np.random.default_rng(seed)
    out = []
    for k in range(count):
        empty = 0.1 + 0.5 * k / max(1, count - 1)
        m = rng.integers(1, 5, size=DIMS).astype(np.uint8)
        m[rng.random(DIMS) < empty] = 0
        m[0] = np.where(m[0] == 0, 1, m[0])  # the clamped slab stays whole
        o = rng.random(DIMS)
        out.append((f"random{k}_empty{empty:.2f}", m, o))
    return out


def bodies() -> list[tuple[str, np.ndarray, np.ndarray]]:
    """The designed bars, the reference bodies (when ../shared is present) and the random bodies."""
    out = []
    for design in DESIGNS:
        m, o = designed_bar(design)
        out.append((design.replace(" ", "_"), m, o))
    if REF_DIR.is_dir():
        for name in REF_BODIES:
            c = load_refcase(REF_DIR / f"{name}.json")
            out.append((name, c.materials, np.mod(c.phase_offsets, 1.0)))
    return out + random_bodies()


def cases() -> Iterator[tuple[str, np.ndarray, np.ndarray, PhysicsParams]]:
    """(name, materials, offsets, params) of every digested simulation."""
    bend = physics_params_from_config(BEND_PHYSICS)
    rest = physics_params_from_config({**BEND_PHYSICS, "stop_at_rest": True})
    paper = PhysicsParams.paper()
    paper2 = paper.replace(contact_model="voxelyze2")
    for name, m, o in bodies():
        yield f"bend/{name}", m, o, bend
        yield f"bend_rest/{name}", m, o, rest
    for name, m, o in bodies():
        po = (o - 0.5) * 4.0 * np.pi  # offsets spread over several cycles, as the paper's controllers give
        yield f"paper/{name}", m, po, paper
        yield f"paper_voxelyze2/{name}", m, po, paper2
    if REF_DIR.is_dir():
        for name in REF_BODIES:  # the reference cases as recorded (their own parameters and offsets)
            c = load_refcase(REF_DIR / f"{name}.json")
            yield f"refcase/{name}", c.materials, c.phase_offsets, c.params


def rewound_cases() -> Iterator[tuple[str, np.ndarray, np.ndarray, np.ndarray, PhysicsParams]]:
    """(name, materials, offsets run first, offsets digested, params) of simulations digested right after one of
    the same body with other offsets (the engine rewinds instead of setting up; under the bench preset it
    continues from the settled state it kept), and of the environments' paths: the floor with gravity, a fluid,
    and an inclined floor (the scalar voxel path) under the later contact law."""
    bend2 = physics_params_from_config({**BEND_PHYSICS, "stop_time_s": 2.0})
    bench = physics_params_from_config({"preset": "bench"})
    vessel = physics_params_from_config({"preset": "vessel"})
    slope = vessel.replace(contact_model="voxelyze2", floor_slope_deg=10.0, stop_time=0.2)
    picked = [b for b in bodies() if b[0] in ("bilayer", "random1_empty0.17", "random5_empty0.46") + REF_BODIES]
    for name, m, o in picked:
        other = np.roll(o, 1)
        po, pother = (o - 0.5) * 4.0 * np.pi, (other - 0.5) * 4.0 * np.pi
        yield f"rewound_bend/{name}", m, other, o, bend2
        yield f"bench/{name}", m, None, po, bench
        yield f"rewound_bench/{name}", m, pother, po, bench
        yield f"vessel/{name}", m, None, po, vessel
        yield f"slope_voxelyze2/{name}", m, None, po, slope


def digest_after(m: np.ndarray, first: np.ndarray | None, o: np.ndarray, params: PhysicsParams) -> str:
    """digest() of the simulation of (m, o) run right after one of (m, first) when `first` is given."""
    if first is not None:
        simulate(m, first, params)
    return digest(m, o, params)


def digest(m: np.ndarray, o: np.ndarray, params: PhysicsParams) -> str:
    """sha256 of one simulation's final positions, orientations, trace, per-step largest speed and step count."""
    r = simulate(m, o, params)
    h = hashlib.sha256()
    for a in (r.final_positions, r.final_orientations, r.trace, r.max_speed_per_step):
        h.update(np.ascontiguousarray(a).tobytes())
    h.update(str(int(r.num_steps)).encode())
    return h.hexdigest()


DIGESTS: dict[str, str] = {
    "bend/bottom_half_active": "d05b35530212dc33307506277185e92617515832fcec9d7e31e11326b844db3a",
    "bend_rest/bottom_half_active": "678a3c9b7d0c3da007befd8d891fb1d52cfce2f7031dd75f850cac0036cfdb89",
    "bend/top_half_active": "5247c43e16cc30f80e18bec6b603759d2949a26625b8e1e6050997ddeb920f5c",
    "bend_rest/top_half_active": "72173288caa992c5cb644a5f88a0a5484c51f7e8ef3368b97c351ec25bca97a6",
    "bend/bilayer": "d9591add704ac1256162240499bac448708cdf108aa8e70f3b09bc26cbdde613",
    "bend_rest/bilayer": "64386b0694f586c8343286a3093f45942417051a1bd80ff408ce65bdf37800cc",
    "bend/filled_one_phase": "47aa2ed45ec82267ca66c0714a74ea513d7724efc079cffa9373522b5e629e16",
    "bend_rest/filled_one_phase": "e918ea1a0ef034edfde404c48892dc6a28182e41a07e619b8d0c47fdcaf4893e",
    "bend/random_p50_s2": "15d670fb5dcad76809947186f97d8f0b4a603a151a34dc41b7f54ef04bd09328",
    "bend_rest/random_p50_s2": "7e8649669c53a341b3f13315d8d18b2a312b86c025438cdde7d4d9024cf72d20",
    "bend/authors_neat_fittest": "b500fd6bf469c68aa6150ab7420cdd1a59b96f43dd0dc10c7d43fd19f1b8b0a5",
    "bend_rest/authors_neat_fittest": "6f179f6a34540eeee6ea0bed2ca6e095ec6b744a8424fb4a5b7b6b109d77fed6",
    "bend/authors_ga_fittest": "ada64218c0b15111bc45c0fd280a12600141ab10d7d5b02cfb018d219e9bcd64",
    "bend_rest/authors_ga_fittest": "fa4740947bd1372c168ffb218a63bea479d571c1b1cb9d77d543728e24722927",
    "bend/authors_hyperneat_fittest": "9d873cd213e426443be777c8d291e96a709f847312ae851d0dd4f49bc506cac1",
    "bend_rest/authors_hyperneat_fittest": "b635f14bfe16ef863201e428605ccf809d7d45b2e0bcea0c476a2c1f195aef09",
    "bend/random0_empty0.10": "c3189a8fcfc7092b5a14d24445ab0b00bef173eb2d5f2167800205c8395e6327",
    "bend_rest/random0_empty0.10": "c3189a8fcfc7092b5a14d24445ab0b00bef173eb2d5f2167800205c8395e6327",
    "bend/random1_empty0.17": "e3390287715d41a6f3067ed9d74017964ff442566fe25ce4570b715c81a3bac9",
    "bend_rest/random1_empty0.17": "e3390287715d41a6f3067ed9d74017964ff442566fe25ce4570b715c81a3bac9",
    "bend/random2_empty0.24": "f370e075d14fa1b10ce20f628b71051d21beab0e87274f29be97660ad7f35603",
    "bend_rest/random2_empty0.24": "f370e075d14fa1b10ce20f628b71051d21beab0e87274f29be97660ad7f35603",
    "bend/random3_empty0.31": "12ef572c81d6012b7fd6256c402d0e24f9fd92cce53f7616760b5e92a784f101",
    "bend_rest/random3_empty0.31": "12ef572c81d6012b7fd6256c402d0e24f9fd92cce53f7616760b5e92a784f101",
    "bend/random4_empty0.39": "65969086fdd56a7b663f8c1435b8e50e6705b8675fefa1034e4cd8499d3b4f46",
    "bend_rest/random4_empty0.39": "65969086fdd56a7b663f8c1435b8e50e6705b8675fefa1034e4cd8499d3b4f46",
    "bend/random5_empty0.46": "11849fbb21b2d0ba6c1f12d72dfe881d94ad4f19bdfe779705af74792d3adc20",
    "bend_rest/random5_empty0.46": "11849fbb21b2d0ba6c1f12d72dfe881d94ad4f19bdfe779705af74792d3adc20",
    "bend/random6_empty0.53": "36b0956a03c0af3eab6ab1b33dc0af80290d2b474bad2b2a20a68911f5d4eb87",
    "bend_rest/random6_empty0.53": "36b0956a03c0af3eab6ab1b33dc0af80290d2b474bad2b2a20a68911f5d4eb87",
    "bend/random7_empty0.60": "6ac78463ffd403498262d75dd7bfe9234c8be47b133a22c6ef3894a9b022446e",
    "bend_rest/random7_empty0.60": "6ac78463ffd403498262d75dd7bfe9234c8be47b133a22c6ef3894a9b022446e",
    "paper/bottom_half_active": "b539b6c0d4e6221cd65e0355dcb6699f7a4128cfe6ad7e795efcc608382084df",
    "paper_voxelyze2/bottom_half_active": "b539b6c0d4e6221cd65e0355dcb6699f7a4128cfe6ad7e795efcc608382084df",
    "paper/top_half_active": "fd44b7999b90ff9f1350985e00207c177859afe2989f4876d965b9a01e9a9aba",
    "paper_voxelyze2/top_half_active": "fd44b7999b90ff9f1350985e00207c177859afe2989f4876d965b9a01e9a9aba",
    "paper/bilayer": "bbcc92762bba87f4d83efa549cbba9307f4fc72c1a9e27b8202aa72d11246ca1",
    "paper_voxelyze2/bilayer": "bbcc92762bba87f4d83efa549cbba9307f4fc72c1a9e27b8202aa72d11246ca1",
    "paper/filled_one_phase": "365c31d1c171a4bd6833bbfaa8e61044027af10088ecc0bc82b5d1225bb296f4",
    "paper_voxelyze2/filled_one_phase": "365c31d1c171a4bd6833bbfaa8e61044027af10088ecc0bc82b5d1225bb296f4",
    "paper/random_p50_s2": "83ea5ce1ea95cbf1d47ddd85b146c1fa2f8de2a9404fb05235def4c32bfef384",
    "paper_voxelyze2/random_p50_s2": "0f186d033780bd416483f83ed12ddc4c6b57c56b4516b8d5c9832e0c6335b6ea",
    "paper/authors_neat_fittest": "89be1daf1162ef5a7f5dff1a2e96fbeac8a2ab13055bdf81043f7390ac5864ea",
    "paper_voxelyze2/authors_neat_fittest": "f54a61d4aecf77192d772e5faa60096c9eb529d4727728b285a5ae60c27d9e87",
    "paper/authors_ga_fittest": "53eb4120e9c1deeb318700ef500f99697317ab1c4268448e9038155e613033b2",
    "paper_voxelyze2/authors_ga_fittest": "3089d45af2f35260593e7e0e11efecea048a5604981fe4b2793601d31155f5ed",
    "paper/authors_hyperneat_fittest": "4270c8044b2cc01dde2a86819ab38cda38a6ac72d17d64f5c3caa53da64a819b",
    "paper_voxelyze2/authors_hyperneat_fittest": "4400fe9ce49ac91492bfa7621e8282c6abf8f742919c6e4490dbd726c15dc36b",
    "paper/random0_empty0.10": "1420c88530b472274efef90ee21556ae18e7f06e129f3de9fe7f1654e1970468",
    "paper_voxelyze2/random0_empty0.10": "d04163a83c6d8228fe3b8f8ef3314f9940bb8cfb6f5de6ea2105882938cd9bb2",
    "paper/random1_empty0.17": "f9e0e8b70cbb03b0b7073ec5f05ccf8f861db3690e3d23d5785528f12e2205c2",
    "paper_voxelyze2/random1_empty0.17": "0822ec9a447fdd2edaf4efd7195434b1ec8c35e9a01a17cebe4f01a706123449",
    "paper/random2_empty0.24": "466696e780a68ab67e97bd473c70c39db045b24d898c12ca521f465f9b648de0",
    "paper_voxelyze2/random2_empty0.24": "735f6f51d3b328d5464fe4640f87564f27c1353fc134a382ec71b54f6287877f",
    "paper/random3_empty0.31": "22b550aa0847b388bc5188352af808490cdff191f57a30519c7cb338c7c5d960",
    "paper_voxelyze2/random3_empty0.31": "43ca36142ae303a8d4dd428db6775c94f58742b829300a910d79516e44c70c98",
    "paper/random4_empty0.39": "75ad54e3dbb7b42fc92f42d84012225b4d6e3d5ce623e3c2971bbedb437c828c",
    "paper_voxelyze2/random4_empty0.39": "7a0f7853458fd6f0719cf50c945e1be0e4ad3e4d3d1ae97f91ae34ebe1e1bd4c",
    "paper/random5_empty0.46": "42f5d31006f6ac4946c750070e3095903f51915b2f31fa900cd73791af686a10",
    "paper_voxelyze2/random5_empty0.46": "d1d7872e86cca892560cf08e055685f68348661d6712795e60cc460d6e3644be",
    "paper/random6_empty0.53": "be747196e3c536110fd9c52eda8f8c6288390a216133be296a2f98f5735fc8ee",
    "paper_voxelyze2/random6_empty0.53": "b70bb4501609263c33a53299e2eec65b62dbe31aeee4920f316105425b9c9933",
    "paper/random7_empty0.60": "cc29485ed910b89e6a58338b67c043c0086157024f6c8bdb5c909aaf53164849",
    "paper_voxelyze2/random7_empty0.60": "929167c7816c0fde698d28d9225f7686d38969ca98268286cb67dccef2719a7f",
    "refcase/random_p50_s2": "cbed05261bdccd241c8adae579ae672b71dccc35c81fb0d1ec8d2e60372cad64",
    "refcase/authors_neat_fittest": "996f81b305e029d4ebf7d8a45bbe02294dc2eca851466aa0c59e30dac8604e70",
    "refcase/authors_ga_fittest": "9494673af831ead0899b3a32e2febab42824d630f5d579a4e8554050ba13f148",
    "refcase/authors_hyperneat_fittest": "2170ac5ff0b5f879cb29968ee8f805fd55ae80d9824f89843ae32d31caba254a",
    # rewound_cases(): computed by the same engine (its installed module, kept before the speed-ups were built)
    "rewound_bend/bilayer": "29730dc343cb41cd2cbebede0b4371b261754fe800e63adbd84d601acdac178f",
    "bench/bilayer": "1101b600341d936afeb5f7473fdeb8ffdcc2e9094f6ae1de106e459eefde9351",
    "rewound_bench/bilayer": "1101b600341d936afeb5f7473fdeb8ffdcc2e9094f6ae1de106e459eefde9351",
    "vessel/bilayer": "27f469bba0d4bff318c6209cdad17cc7854041450b1ce49fd740a16df65189d9",
    "slope_voxelyze2/bilayer": "543563472a2f2ac8b525485eb9edc24167f7cb21db1077ecd8482df2d0fe9339",
    "rewound_bend/random_p50_s2": "00cfe049371a5f02f2e4e328c0a84cc012e91fb4cd1df304b3da5929bcb6d76b",
    "bench/random_p50_s2": "58c7daaf097b09b9ee39b6d335b6eec09cf85bf3fa84924251301965f97276bd",
    "rewound_bench/random_p50_s2": "58c7daaf097b09b9ee39b6d335b6eec09cf85bf3fa84924251301965f97276bd",
    "vessel/random_p50_s2": "57a9727252ef2f32205c5b43860c0a0955291fbe9665ee377390fc5918306673",
    "slope_voxelyze2/random_p50_s2": "a6c0ac3b5b1f8da6d59f565b8423fe425edf1528804d27278c775f760b3947a7",
    "rewound_bend/authors_neat_fittest": "29855744f34a89708c2130a3e86351c804fc8f01b9cfd7a81f273571254dbf32",
    "bench/authors_neat_fittest": "8bb74f0282c4d60bfd4ac0c8f67fd87f3a330997e110004ded7a40b8b5f54003",
    "rewound_bench/authors_neat_fittest": "8bb74f0282c4d60bfd4ac0c8f67fd87f3a330997e110004ded7a40b8b5f54003",
    "vessel/authors_neat_fittest": "0ecc7cb878d0f698276465db8ac2c0a4bc714c3a838cd0430cb2a4944ab6668b",
    "slope_voxelyze2/authors_neat_fittest": "4029c4d2c2c5639e61e6a137916e1b32039df5d83a09fa29865d171098646653",
    "rewound_bend/authors_ga_fittest": "0c9a2b09326470493f1a280f51df452b89ba4abe8c8290be4918653f71c63c0d",
    "bench/authors_ga_fittest": "ac281147238e7d102dabb11a0f4576e6807502b3614236e5de4ba5f146595bb8",
    "rewound_bench/authors_ga_fittest": "ac281147238e7d102dabb11a0f4576e6807502b3614236e5de4ba5f146595bb8",
    "vessel/authors_ga_fittest": "f6fbd22defc75fe069dc321f91741adb94ebe43c8032ae4f535ac21acdd60a7e",
    "slope_voxelyze2/authors_ga_fittest": "ba8fdca34ac45b66014300f8b3a83edfb2d38bdedf74b6b9fb4889c5bef5786a",
    "rewound_bend/authors_hyperneat_fittest": "5d838a3c17dab10af162ef4f18fb9a7109c3f762da04328f1d9ae9e7a13818a5",
    "bench/authors_hyperneat_fittest": "cf116a59e2c43f3a4aed8410913dcd267bc4f310b2e884f51e5b79a0efc20398",
    "rewound_bench/authors_hyperneat_fittest": "cf116a59e2c43f3a4aed8410913dcd267bc4f310b2e884f51e5b79a0efc20398",
    "vessel/authors_hyperneat_fittest": "6fdd9362cc12e2acbd33b42767400917ec64860fbde3396091bc02543e23d60f",
    "slope_voxelyze2/authors_hyperneat_fittest": "b89702f63a6f18e1da9ee798c8e643d9451c9679cd52f39a59fe3c3750bc0529",
    "rewound_bend/random1_empty0.17": "a4766d1283995ea2146b9e6c9f282858e9ee70e3b2b5fa484e393b0933abcf27",
    "bench/random1_empty0.17": "c0591a66c4fb0e221736066122efcf047da82f8ab3d1113c43c26001ae9b1804",
    "rewound_bench/random1_empty0.17": "c0591a66c4fb0e221736066122efcf047da82f8ab3d1113c43c26001ae9b1804",
    "vessel/random1_empty0.17": "53b6bdb9eae655ba289df7a48bc37c2a261564482fb157dda6a5997ae7b8ce34",
    "slope_voxelyze2/random1_empty0.17": "e111b373955931740c6f75f48d663ee7eb21a5b6d29bafaf0490e482966efef6",
    "rewound_bend/random5_empty0.46": "9bc5320c61d62d83da31f5869d9194957f911cfabcf460b36cf0de3050ba240a",
    "bench/random5_empty0.46": "4a248075463a4beae05b291e45e014e86b315b38d279339f99ba1a442c1e9f89",
    "rewound_bench/random5_empty0.46": "4a248075463a4beae05b291e45e014e86b315b38d279339f99ba1a442c1e9f89",
    "vessel/random5_empty0.46": "2dc361f30673eab1c393b04a853defb03f9c62a0b288787d96944f7c912823a8",
    "slope_voxelyze2/random5_empty0.46": "f7b5646876882e2c9a05834ec0603398197a1aa44fa9ae20b7b84a2b56f41dc1",
}
"""Computed by the engine of commit 3742a24 (src/voxsim as of 266d964), before the bending-task speed-ups (see the module's docstring)."""


def test_digests_cover_every_case():
    """Every case has a recorded digest (a case added without one would pass silently)."""
    names = [name for name, *_ in cases()] + [name for name, *_ in rewound_cases()]
    assert len(names) == len(set(names))
    missing = [n for n in names if n not in DIGESTS]
    assert not missing, f"no recorded digest for {missing}"


@pytest.mark.parametrize("name, m, o, params", [pytest.param(*c, id=c[0]) for c in cases()
                                                 if not c[0].startswith("bend")])
def test_paper_task_bits_unchanged(name, m, o, params):
    """The paper's 22-step task gives the bits the engine gave before its speed-ups (milliseconds each)."""
    assert digest(m, o, params) == DIGESTS[name], f"{name}: the engine's result changed"


EVERY_BODY = os.environ.get("SOFTCOEVO_ENGINE_BITS") == "all"
"""The bending task's random bodies with hard voxels take ten times the steps (15-30 s each): a default run
checks two of the eight (random1, random5: holes and hard voxels both); SOFTCOEVO_ENGINE_BITS=all checks
every recorded case, as an engine change should before it lands."""


def _checked_by_default(name: str) -> bool:
    return EVERY_BODY or "/random" not in name or "random1_" in name or "random5_" in name or "random_p50" in name


@pytest.mark.slow
@pytest.mark.parametrize("name, m, o, params", [pytest.param(*c, id=c[0]) for c in cases()
                                                 if c[0].startswith("bend")])
def test_bending_task_bits_unchanged(name, m, o, params):
    """The bending task (12 s, with and without the stop at rest) gives the bits the engine gave before its
    speed-ups (about a second each; bodies with hard voxels longer)."""
    if not _checked_by_default(name):
        pytest.skip("a random body with hard voxels: checked with SOFTCOEVO_ENGINE_BITS=all")
    assert digest(m, o, params) == DIGESTS[name], f"{name}: the engine's result changed"


@pytest.mark.parametrize("name, m, first, o, params", [pytest.param(*c, id=c[0]) for c in rewound_cases()
                                                        if not c[0].startswith("rewound_bend")])
def test_environment_and_rewound_bits_unchanged(name, m, first, o, params):
    """The rewound and settled-state paths and the environments' paths give the bits the engine gave before."""
    assert digest_after(m, first, o, params) == DIGESTS[name], f"{name}: the engine's result changed"


@pytest.mark.slow
@pytest.mark.parametrize("name, m, first, o, params", [pytest.param(*c, id=c[0]) for c in rewound_cases()
                                                        if c[0].startswith("rewound_bend")])
def test_rewound_bending_task_bits_unchanged(name, m, first, o, params):
    """A bending-task run right after one of the same body (rewound) gives the bits the engine gave before."""
    assert digest_after(m, first, o, params) == DIGESTS[name], f"{name}: the engine's result changed"


@pytest.mark.slow
@pytest.mark.parametrize("width", ["1", "4"])
def test_engine_bits_other_simd_widths(width, monkeypatch):
    """The narrower kernels (scalar, AVX2) give the same bits on bodies with holes under the bending task."""
    monkeypatch.setenv("VOXSIM_SIMD", width)
    bodies = ("random_p50", "random1", "random5") if EVERY_BODY else ("random1",)
    picked = [c for c in cases() if c[0].startswith("bend_rest/") and any(b in c[0] for b in bodies)]
    assert picked
    for name, m, o, params in picked:
        assert digest(m, o, params) == DIGESTS[name], f"{name} (VOXSIM_SIMD={width}): the engine's result changed"


if __name__ == "__main__":
    import sys

    if sys.argv[1:] != ["--rewound"]:
        for name, m, o, params in cases():
            print(f'    "{name}": "{digest(m, o, params)}",', flush=True)
    for name, m, first, o, params in rewound_cases():
        print(f'    "{name}": "{digest_after(m, first, o, params)}",', flush=True)
