# %% [markdown]
# # The Lønstrup slide of 1 December 2008: a reproducible MPM case study
#
# Seed paper, Section 3 (Andersen & Andersen, "Material-point-method analysis of
# collapsing slopes"): a clay body slides on sand along an inclined interface at the
# cliff coast between Lønstrup and Rubjerg Knude.  This notebook regenerates the
# whole analysis from nothing: the cross-section, the initial stress, the trigger,
# the slide with HDF5 + XDMF snapshots under `build/casestudy/`, the final ground
# surface and its comparison with the profiles.
#
# **Everything geometric is a reconstruction.**  The paper's GIS profile, survey and
# layer data are not public; `casestudy/lonstrup/data/README.md` gives the provenance
# of every number.  The "post-slide profile" is *reconstructed from the paper's
# description of its own simulated final state*, not the survey of 3 December 2008,
# and is labelled so in every plot.  A comparison with it measures agreement with
# the paper's description, not with the site.
#
# **Model** (paper §3.2–3.3): 80 × 32 cells, h = 2.5 m, 3 × 3 points per cell
# (10 956 points; the paper has 10 977); undrained clay E = 20 MPa, ν = 0.40,
# ρ0 = 1900 kg/m³, c = 100 kPa, φ = 1°, ψ = 0° (body 0); drained sand, same E, ν,
# ρ0, c = 0, φ = 35°, ψ = 5°, dilation cut-off at e0 = 0.5, e_max = 0.8 (body 1);
# frictional contact clay–sand μ = 0.6 with pympm's default contact (colour-gradient
# normals, detection from the particle domains, `min_share` 0.03; section 7 compares
# the earlier setting); Δt = 0.002 s.  Initial stress by gradually applied gravity
# with damping (elastic stand-in), then switch to Mohr–Coulomb and raise the clay
# density (the trigger).

# %%
import os
import pathlib
import time
from dataclasses import replace

import h5py
import matplotlib.pyplot as plt
import numpy as np

import pympm
from casestudy.lonstrup import geometry as geo
from casestudy.lonstrup import post
from casestudy.lonstrup import scene as S
from casestudy.lonstrup import slide as L

T_START = time.perf_counter()
QUICK = os.environ.get("PYMPM_QUICK", "") not in ("", "0")
P = L.QUICK() if QUICK else L.Params()
ROOT = pathlib.Path(geo.__file__).resolve().parents[2]       # the repository
OUT = os.environ.get("PYMPM_CASESTUDY_OUT") or str(ROOT / "build" / ("casestudy" + ("-quick" if QUICK else "")))
os.makedirs(OUT, exist_ok=True)
WALL = {}
print("quick mode" if QUICK else "full resolution", "| output in", OUT)
print(f"grid {P.scene.geometry.nx} x {P.scene.geometry.ny} cells, h = {P.scene.geometry.h} m, "
      f"{P.scene.geometry.ppc}^2 points per cell, dt = {P.scene.dt} s, interp {P.scene.interp}, "
      f"threads {P.scene.threads}")
print("contact: clay-sand mu =", P.mu, "| hierarchy (master first):",
      ["clay" if b == geo.CLAY else "sand" for b in P.order],
      f"| normals {P.normals!r}, detect {P.detect!r}, min_share {P.min_share:g}")


def fmt(v, nd=2):
    if isinstance(v, tuple):
        return "(" + ", ".join(fmt(x, nd) for x in v) + ")"
    return f"{v:.{nd}f}" if isinstance(v, float) else str(v)


# %% [markdown]
# ## 1. Initial stress
#
# Gravity is ramped from 0 to 9.81 m/s² in 50 increments over 1 s with local damping
# 0.5, then held with damping until the kinetic energy is below 10⁻⁶ × the strain
# energy (`scene.initial_stress`).  The stage is elastic (same E, ν, ρ without the
# plastic limits): with Mohr–Coulomb from the start the cohesionless sand begins at
# the apex of its yield surface and yields along the loading path
# (`casestudy/README.md`).  The settled σ is compared with a K0 field: σv = g∫ρ dz
# over the column, σh = K0 σv, in the level parts of the section.

# %%
w, c = time.perf_counter(), time.process_time()
st = L.settle(P)
WALL["initial stress"] = time.perf_counter() - w
CPU = {"initial stress": time.process_time() - c}
print(f"settled in {st.steps} steps ({st.ramp_steps} ramp), kinetic/strain = {st.ratio:.2e}, "
      f"{WALL['initial stress']:.1f} s")
k0 = S.k0_compare(st)
print("K0 comparison (relative L2, area-weighted):")
for k in ("syy_level", "syy_all", "sxx_level", "sxx_jaky_level"):
    print(f"  {k:16s} {k0[k]:.3f}")
print(f"  K = sum sxx / sum syy in the level parts: {k0['K_level']:.3f} "
      f"(nu/(1-nu) = {0.4 / 0.6:.3f}, Jaky 1 - sin 35 = {1 - np.sin(np.radians(35)):.3f})")

# %%
b0 = st.built
ref = S.k0_field(b0.pos0, b0.material, b0.section, b0.params)
lev = S.level_mask(b0.pos0, b0.section)
fig, axs = plt.subplots(1, 3, figsize=(15, 4.2))
sc = axs[0].scatter(st.pos[:, 0], st.pos[:, 1], c=st.stress[:, 1] / 1e3, s=2, cmap="viridis")
fig.colorbar(sc, ax=axs[0], label="σyy [kPa]")
axs[0].set_aspect("equal")
axs[0].set_title("settled σyy")
axs[1].plot(-ref["sv"] / 1e3, -st.stress[:, 1] / 1e3, ".", ms=1, color="0.6", label="all points")
axs[1].plot(-ref["sv"][lev] / 1e3, -st.stress[lev, 1] / 1e3, ".", ms=1.5, label="level parts")
m = -ref["sv"].min() / 1e3
axs[1].plot([0, m], [0, m], "k-", lw=0.8, label="σyy = σv")
axs[1].set_xlabel("overburden σv = g∫ρ dz [kPa]")
axs[1].set_ylabel("−σyy [kPa]")
axs[1].legend(markerscale=6)
axs[2].plot(-ref["sv"][lev] / 1e3, -st.stress[lev, 0] / 1e3, ".", ms=1.5, label="settled σxx")
axs[2].plot([0, m], [0, 0.4 / 0.6 * m], "k-", lw=0.8, label="K0 = ν/(1−ν)")
axs[2].plot([0, m], [0, (1 - np.sin(np.radians(35))) * m], "k--", lw=0.8,
            label="K0 = 1 − sin φ (Jaky)")
axs[2].set_xlabel("σv [kPa]")
axs[2].set_ylabel("−σxx [kPa]")
axs[2].set_title("level parts")
axs[2].legend(markerscale=6)
fig.tight_layout()

# %% [markdown]
# ## 2. The trigger: the smallest clay density that starts the slide
#
# From the settled state the materials are switched to Mohr–Coulomb, contact is
# enabled and the clay density is raised to a trial value.  **Criterion:** the slide
# has started if the largest displacement of any clay point exceeds one cell (h) within
# a short run (3 s; quick mode: 1 m within 1.5 s).  **Bisection** over the bracket
# [1900, 8000] kg/m³ (1900, the natural density, should stand; 8000 slides), to a
# tolerance of 50 kg/m³; the reported density is the upper end of the final bracket.
# If the natural density already met the criterion (it did with `min_share` 0.2,
# an earlier contact default, section 7), there would be nothing to bisect: the
# trigger would be at or below 1900 kg/m³, and the runout bisection below would
# start from 1900.  With the default contact 1900 kg/m³ stands.

# %%
w = time.perf_counter()
trig = L.find_trigger(st, P, log=print, allow_low=True)
WALL["trigger bisection"] = time.perf_counter() - w
RHO = trig["density"]
if trig["met_at_low_end"]:
    print(f"\nthe natural density {RHO:.0f} kg/m^3 already slides ({trig['criterion']}): "
          f"trigger <= {RHO:.0f} kg/m^3, no bisection; {WALL['trigger bisection']:.1f} s")
else:
    print(f"\ntrigger density: {RHO:.0f} kg/m^3 (bracket {trig['bracket'][0]:.0f}-"
          f"{trig['bracket'][1]:.0f}; criterion: {trig['criterion']}); "
          f"{len(trig['trials'])} runs, {WALL['trigger bisection']:.1f} s")

# %%
tr = np.array([(r, d) for r, d, _, _ in trig["trials"]])
o = np.argsort(tr[:, 0])
fig, ax = plt.subplots(figsize=(6, 3.8))
ax.plot(tr[o, 0], tr[o, 1], "o-")
ax.axhline(L.threshold(P), color="k", lw=0.8, ls="--", label="threshold")
ax.axvline(RHO, color="r", lw=0.8, label=f"trigger {RHO:.0f} kg/m³")
ax.set_xlabel("clay density [kg/m³]")
ax.set_ylabel(f"largest clay displacement in {P.T_short:g} s [m]")
ax.legend()
ax.set_title("bisection trials")
fig.tight_layout()

# %% [markdown]
# ### The density of the slide run: the smallest that brings the clay to the beach
#
# Started, the slide need not reach the beach.  A second bisection, over
# [trigger, 6000] kg/m³ to 100 kg/m³, finds the smallest density at which the clay
# front (1st percentile of the clay x) passes the toe of the slope (x = 90 m) by
# t = 5.8 s, the time at which the paper's clay and sand interact on the beach
# (§3.3, Fig. 4).  The slide run below uses that density.  The criterion takes a
# time from the paper's narrative, not the final position; where the clay comes to
# rest is then a result.  The bracket ends at 6000 kg/m³ (`Params.runout_hi`), not
# at the trigger bracket's 8000: with the default contact the 8000 kg/m³ run fails
# (det F ≤ 0 in the sand at 2.95 s) and the 7000 kg/m³ run loses a point off the
# top of the grid at 5.5 s, both before the clay reaches the beach; the earlier
# contact gives the same density with either bracket (4 466 kg/m³).

# %%
w = time.perf_counter()
runout = L.find_runout(st, P, lo=RHO, log=print)
WALL["runout bisection"] = time.perf_counter() - w
RHO_RUN = runout["density"]
print(f"\nslide-run density: {RHO_RUN:.0f} kg/m^3 ({RHO_RUN / 1900:.2f} x 1900; bracket "
      f"{runout['bracket'][0]:.0f}-{runout['bracket'][1]:.0f}; criterion: {runout['criterion']}); "
      f"{len(runout['trials'])} runs, {WALL['runout bisection']:.1f} s")

# %% [markdown]
# ## 3. The slide
#
# At the slide-run density, undamped, FLIP, Δt = 0.002 s, until the sliding motion
# stops or at most 12 s.  **Stop criterion:** the clay's sliding kinetic energy
# (½ Σ m u², u the mean velocity of each clay point over the last 0.5 s) below 1 % of
# its peak, after 1 s; the particle kinetic energy itself keeps a floor of elastic
# ringing and FLIP noise (`slide.py`).  Snapshots every 0.5 s plus t = 0, 2.9, 5.8,
# 9.0 s and the last state go to `build/casestudy/slide.h5` with an XDMF sidecar
# (ParaView); the energy history (every 25 steps) to `/history` in the same file.

# %%
P = replace(P, clay_density=RHO_RUN)
H5 = os.path.join(OUT, "slide.h5")
c = time.process_time()
res = L.run(st, P, output=H5)
CPU["slide"] = time.process_time() - c
WALL["slide (stepping)"] = res.wall - res.wall_output
WALL["slide (HDF5 output)"] = res.wall_output
print(f"slide: {res.steps} steps to t = {res.steps * P.scene.dt:.2f} s, ended by {res.stopped}; "
      f"{res.wall:.1f} s ({res.wall_output:.1f} s of it writing HDF5)")
if res.failure:
    print("FAILURE:", res.failure)
print("bodies at the end:", res.contact["bodies"], "| contact nodes in the last step:",
      res.contact["interface_nodes"])
with h5py.File(H5, "r") as f:
    steps = sorted(f["step"])
    times = [float(f["step"][s].attrs["time"]) for s in steps]
    print(f"{H5}: {len(steps)} snapshots, t = {times[0]:.1f} .. {times[-1]:.1f} s; "
          f"paper times present: {[t for t in L.PAPER_TIMES if any(abs(t - x) < 1e-9 for x in times)]}")
print("XDMF:", pympm.io.xdmf_path(H5), os.path.exists(pympm.io.xdmf_path(H5)))

# %% [markdown]
# ### Configuration at t = 0, 2.9, 5.8 and 9.0 s (cf. the paper's Fig. 4)
#
# Sand dark, clay light; stripes of 10 m from the initial x show the mechanism.

# %%
M_TOE = float(geo.read_profile(geo.DATA / "pre_slide_profile.csv")[0, 0])
SNAPS = sorted(res.snaps)
stripes = geo.stripes(b0.pos0)
sec = b0.section
fig, axs = plt.subplots(len(SNAPS), 1, figsize=(11, 3.1 * len(SNAPS)), sharex=True)
for ax, t in zip(np.atleast_1d(axs), SNAPS):
    geo.plot_configuration(ax, res.snaps[t]["pos"], b0.material, stripes,
                           size=3 if not QUICK else 8, surface=sec.surface, survey=sec.survey)
    ax.set_facecolor("#dceaf5")
    ax.set_xlim(40, 200)
    ax.set_ylim(-22, 50)
    ax.set_title(f"t = {t:.1f} s")
np.atleast_1d(axs)[0].legend(loc="lower right", fontsize=8)
fig.tight_layout()

# %% [markdown]
# ### Plastic strain and velocity

# %%
fig, axs = plt.subplots(len(SNAPS), 2, figsize=(15, 2.9 * len(SNAPS)), sharex=True)
axs = np.atleast_2d(axs)
vmax = max(np.hypot(*res.snaps[t]["vel"].T).max() for t in SNAPS) or 1.0
for row, t in zip(axs, SNAPS):
    s = res.snaps[t]
    a = row[0].scatter(s["pos"][:, 0], s["pos"][:, 1], c=np.log10(s["eps_p"] + 1e-6), s=2,
                       cmap="magma_r", vmin=-4, vmax=0.5)
    row[0].set_title(f"t = {t:.1f} s: log10 equivalent plastic strain")
    v = np.hypot(*s["vel"].T)
    bb = row[1].scatter(s["pos"][:, 0], s["pos"][:, 1], c=v, s=2, cmap="viridis", vmin=0,
                        vmax=vmax)
    row[1].set_title(f"t = {t:.1f} s: speed [m/s]")
    for ax in row:
        ax.set_aspect("equal")
        ax.set_xlim(40, 200)
        ax.set_ylim(-22, 50)
fig.colorbar(a, ax=axs[:, 0], shrink=0.6, label="log10 ε_p")
fig.colorbar(bb, ax=axs[:, 1], shrink=0.6, label="|v| [m/s]")

# %% [markdown]
# ### Bodies created by the dilation cut-off
#
# A sand point whose void ratio e = (1 + e0) det F − 1 reaches e_max = 0.8 returns with
# ψ = 0 from then on and joins a new body (id 2, ranked after clay and sand; friction
# tan φ against the sand).

# %%
s = res.snaps[SNAPS[-1]]
fig, axs = plt.subplots(1, 2, figsize=(15, 4))
for bid, col, lab in ((0, "#d9d9d9", "clay (body 0)"), (1, "#6e6e6e", "sand (body 1)")):
    sel = s["body"] == bid
    axs[0].scatter(s["pos"][sel, 0], s["pos"][sel, 1], s=2, c=col, label=lab)
new = s["body"] >= 2
for bid in np.unique(s["body"][new]):
    sel = s["body"] == bid
    axs[0].scatter(s["pos"][sel, 0], s["pos"][sel, 1], s=10, c="r" if bid == 2 else None,
                   label=f"body {bid}: cut-off ({sel.sum()} points)")
axs[0].set_aspect("equal")
axs[0].set_xlim(40, 200)
axs[0].set_ylim(-22, 50)
axs[0].legend(fontsize=8, markerscale=3)
axs[0].set_title(f"bodies at t = {SNAPS[-1]:.1f} s")
h = res.history
axs[1].plot(h["t"], h["n_cut"])
axs[1].set_xlabel("t [s]")
axs[1].set_ylabel("points past the cut-off")
fig.tight_layout()
sand = b0.material == geo.SAND
print(f"points past the cut-off at the end: {int((s['cut'] > 0).sum())} of {sand.sum()} sand "
      f"points; largest void ratio {np.nanmax(s['e'][sand]):.3f}")

# %% [markdown]
# ### Kinetic energy: when does the slide stop?

# %%
fig, axs = plt.subplots(1, 3, figsize=(16, 3.8))
axs[0].semilogy(h["t"], np.maximum(h["kinetic"], 1e-3), label="particle kinetic (all)")
axs[0].semilogy(h["t"], np.maximum(h["slide_kinetic"], 1e-3), label="clay sliding kinetic (0.5 s)")
axs[0].axhline(P.stop_ratio * np.nanmax(h["slide_kinetic"]), color="k", lw=0.6, ls="--",
               label="stop level")
axs[0].set_xlabel("t [s]")
axs[0].set_ylabel("kinetic energy [J/m]")
axs[0].legend(fontsize=8)
axs[1].plot(h["t"], h["disp_clay"], label="largest clay displacement")
axs[1].plot(h["t"], h["disp_max"], "--", label="largest displacement (all)")
axs[1].set_xlabel("t [s]")
axs[1].set_ylabel("[m]")
axs[1].legend()
axs[2].plot(h["t"], h["clay_front"])
axs[2].axhspan(70, 90, color="orange", alpha=0.15, label="paper: clay at rest, x = 70–90 m")
axs[2].set_xlabel("t [s]")
axs[2].set_ylabel("clay front, 1st percentile of x [m]")
axs[2].legend(fontsize=8)
fig.tight_layout()
k = np.argmax(h["kinetic"])
ks = np.nanargmax(h["slide_kinetic"])
print(f"particle kinetic energy peak {h['kinetic'][k]:.3g} J/m at t = {h['t'][k]:.2f} s; at the end "
      f"{h['kinetic'][-1] / h['kinetic'][k]:.2e} of the peak")
print(f"clay sliding kinetic energy peak {h['slide_kinetic'][ks]:.3g} J/m at t = {h['t'][ks]:.2f} s; "
      f"at the end {h['slide_kinetic'][-1] / h['slide_kinetic'][ks]:.2e} of the peak; stop criterion "
      f"(< {P.stop_ratio:g} x peak) {'met at t = %.2f s' % h['t'][-1] if res.stopped == 'kinetic' else 'not met'}")
for tt in (2.9, 5.8, 9.0):
    j = int(np.argmin(abs(h["t"] - tt)))
    if abs(h["t"][j] - tt) < 0.05:
        print(f"  t = {tt:.1f} s: clay front {h['clay_front'][j]:.1f} m, sliding kinetic "
              f"{h['slide_kinetic'][j] / h['slide_kinetic'][ks]:.2f} of the peak")
tb = h["t"][np.argmax(h["clay_front"] < M_TOE)] if (h["clay_front"] < M_TOE).any() else float("nan")
print(f"clay front passes the toe (x = {M_TOE:g} m) at t = {tb:.2f} s")

# %% [markdown]
# ## 4. The final ground surface against the profiles
#
# Surface: the top of the highest point in every column of one cell width
# (`post.surface_from_points`).  The settled ground lies up to ~0.9 m below the
# pre-slide profile (elastic settlement of a stress-free lattice under gravity,
# E = 20 MPa); the run's toe, crest and level ground are measured against its own
# surface at t = 0, and the RMS misfit is also given with that settlement removed.

# %%
ev = L.evaluate(res)
M = ev["metrics"]
fig, ax = plt.subplots(figsize=(11, 4.5))
ax.plot(sec.surface[:, 0], sec.surface[:, 1], "k-", lw=1, label="pre-slide profile (reconstruction)")
ax.plot(sec.survey[:, 0], sec.survey[:, 1], "r--", lw=1.2,
        label="post-slide profile (RECONSTRUCTION from the paper's description, not the survey)")
ax.plot(ev["initial"][:, 0], ev["initial"][:, 1], ":", color="0.4", label="run, t = 0 (settled)")
ax.plot(ev["surface"][:, 0], ev["surface"][:, 1], "b-", lw=1.5,
        label=f"run, t = {ev['final']['time']:.1f} s")
for x, c in ((M["toe_run"], "b"), (M["crest_run"], "b"), (M["toe_survey"], "r")):
    ax.axvline(x, color=c, lw=0.5, ls=":")
ax.axvspan(70, 90, color="orange", alpha=0.15, label="paper: clay at rest, x = 70–90 m")
ax.set_xlim(40, 200)
ax.set_ylim(-10, 48)
ax.set_xlabel("x [m]")
ax.set_ylabel("z [m a.s.l.]")
ax.legend(fontsize=8, loc="upper left")
fig.tight_layout()

rows = [
    ("toe of the slope / deposit [m]", M["toe_initial"], M["toe_run"], M["toe_pre"], M["toe_survey"]),
    ("runout of the toe (seaward) [m]", 0.0, M["runout"], 0.0, M["runout_survey"]),
    ("crest [m]", M["crest_initial"], M["crest_run"], M["crest_pre"], M["crest_survey"]),
    ("crest retreat (inland) [m]", 0.0, M["crest_retreat"], 0.0, M["crest_retreat_survey"]),
    ("area below the ground [m²]", M["area_initial"], M["area_run"], M["area_pre"], M["area_survey"]),
]
print(f"{'':36s} {'run t=0':>10s} {'run end':>10s} {'pre-slide':>10s} {'post (rec.)':>11s}")
for name, *v in rows:
    print(f"{name:36s} " + " ".join(f"{x:10.2f}" for x in v))
print(f"\nclay front (seaward-most clay): min x {M['clay_front_initial_min']:.1f} -> "
      f"{M['clay_front_min']:.1f} m, 1st percentile {M['clay_front_initial_p1']:.1f} -> "
      f"{M['clay_front_p1']:.1f} m (paper: clay at rest between x = 70 and 90 m)")
print(f"clay upper end (inland-most clay): x {M['clay_back_initial']:.1f} -> {M['clay_back']:.1f} m")
print(f"clay on the surface over x = {fmt(M['clay_surface_range'], 1)} m")
print(f"RMS vertical misfit vs the post-slide reconstruction ({M['rms_stations']} stations): "
      f"run {M['rms_run_vs_survey']:.2f} m, settlement removed {M['rms_corr_vs_survey']:.2f} m; "
      f"pre-slide profile (no slide) {M['rms_pre_vs_survey']:.2f} m")
print(f"area balance: run {100 * M['area_change']:+.2f} % (surface area end vs t = 0), "
      f"reconstruction {100 * M['area_survey_change']:+.2f} % (built to balance); "
      f"particle area sum(V0 det F) {100 * M['particle_area_change']:+.2f} %; "
      f"particle mass {100 * M['mass_change']:+.2g} %")

# %% [markdown]
# ## 5. Sensitivity (one at a time, runs to the stop criterion or 12 s, without output)
#
# Clay density, interface friction, the contact hierarchy, the contact setting
# (the earlier one, and `min_share` 0 alone; section 7), clay cohesion and the
# interpolation, each changed alone from the default run; and a mesh check with the
# cells halved (160 × 64, 3 × 3 points, Δt = 0.001 s, its own initial stress) at the
# same density.  Quick mode runs one variant only.

# %%
def variant(label, **kw):
    q = P
    if "scene" in kw:
        q = replace(q, scene=replace(q.scene, **kw.pop("scene")))
    q = replace(q, **kw)
    return label, q


VARIANTS = [variant(f"clay density {RHO:.0f} (" + ("natural, slides" if trig["met_at_low_end"] else "trigger") + ")",
                    clay_density=RHO),
            variant(f"clay density {RHO_RUN + 1000:.0f}", clay_density=RHO_RUN + 1000),
            variant("mu = 0.4", mu=0.4),
            variant("mu = 0.8", mu=0.8),
            variant("clay master", order=(geo.CLAY, geo.SAND)),
            variant("old contact", normals="hierarchy", detect="velocity", min_share=0.0),
            variant("min_share = 0", min_share=0.0),
            variant("clay c = 80 kPa", scene={"clay_c": 80e3}),
            variant("clay c = 120 kPa", scene={"clay_c": 120e3}),
            variant("interp mpm", scene={"interp": "mpm"}),
            variant("interp gauss2", scene={"interp": "gauss2"})]
if QUICK:
    VARIANTS = VARIANTS[:1]
w = time.perf_counter()
SENS = [("default", P, res, ev)]
for label, q in VARIANTS:
    r = L.run(st, q, keep=())
    SENS.append((label, q, r, L.evaluate(r)))
    print(f"{label:36s} {r.wall:5.1f} s  {r.stopped}")
WALL["sensitivity"] = time.perf_counter() - w

# %%
if not QUICK:
    w = time.perf_counter()
    PF = replace(P, scene=replace(P.scene, dt=P.scene.dt / 2,
                                  geometry=replace(P.scene.geometry, nx=160, ny=64)))
    stf = L.settle(PF)
    rf = L.run(stf, PF, keep=())
    SENS.append(("cells halved", PF, rf, L.evaluate(rf)))
    WALL["mesh check (cells halved)"] = time.perf_counter() - w
    print(f"cells halved: {stf.built.sim.n} points, settle {stf.steps} steps, run {rf.wall:.1f} s, "
          f"{rf.stopped}")

print(f"\n{'variant':36s} {'runout':>7s} {'crest':>7s} {'clay x1%':>8s} {'d_clay':>7s} {'RMS':>6s} "
      f"{'area%':>6s} {'cut':>5s} {'end':>8s} {'t_end':>6s}")
for label, q, r, e in SENS:
    m = e["metrics"]
    print(f"{label:36s} {m['runout']:7.2f} {m['crest_retreat']:7.2f} {m['clay_front_p1']:8.1f} "
          f"{r.history['disp_clay'][-1]:7.2f} {m['rms_run_vs_survey']:6.2f} "
          f"{100 * m['area_change']:+6.2f} {r.history['n_cut'][-1]:5d} "
          f"{r.stopped if not r.failure else 'FAILED':>8s} {r.history['t'][-1]:6.2f}")
    if r.failure:
        print("   ", r.failure)

# %%
fig, ax = plt.subplots(figsize=(11, 4.5))
ax.plot(sec.surface[:, 0], sec.surface[:, 1], "k-", lw=1, label="pre-slide (reconstruction)")
ax.plot(sec.survey[:, 0], sec.survey[:, 1], "r--", lw=1.2, label="post-slide RECONSTRUCTION")
for label, q, r, e in SENS:
    ax.plot(e["surface"][:, 0], e["surface"][:, 1], lw=1.5 if label == "default" else 0.8,
            label=label)
ax.set_xlim(40, 200)
ax.set_ylim(-10, 48)
ax.set_xlabel("x [m]")
ax.set_ylabel("z [m a.s.l.]")
ax.legend(fontsize=7, ncol=2, loc="upper left")
ax.set_title("final surfaces, one-at-a-time variants")
fig.tight_layout()

# %% [markdown]
# One figure per parameter: the final surfaces of its variants beside the
# default run, and the runout of the toe and the clay front against the
# parameter's value (the default is the middle point).

# %%
GROUPS = [("clay density [kg/m³]", "clay density", lambda q: q.clay_density),
          ("interface friction μ", "mu = ", lambda q: q.mu),
          ("clay cohesion [kPa]", "clay c", lambda q: q.scene.clay_c / 1e3),
          ("interpolation", "interp", lambda q: q.scene.interp)]
for title, prefix, value in GROUPS:
    rows = [SENS[0]] + [v for v in SENS[1:] if v[0].startswith(prefix)]
    if len(rows) < 2:
        continue
    rows.sort(key=lambda v: (str(value(v[1])) if isinstance(value(v[1]), str) else value(v[1])))
    fig, axs = plt.subplots(1, 2, figsize=(14, 3.8), gridspec_kw={"width_ratios": [2.2, 1]})
    ax = axs[0]
    ax.plot(sec.surface[:, 0], sec.surface[:, 1], "k-", lw=1, label="pre-slide (reconstruction)")
    ax.plot(sec.survey[:, 0], sec.survey[:, 1], "r--", lw=1.2, label="post-slide RECONSTRUCTION")
    for label, q, r, e in rows:
        ax.plot(e["surface"][:, 0], e["surface"][:, 1], lw=1.6 if label == "default" else 0.9,
                label=f"{value(q)}" + (" (default)" if label == "default" else ""))
    ax.set_xlim(40, 200)
    ax.set_ylim(-10, 48)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m a.s.l.]")
    ax.legend(fontsize=7, loc="upper left", title=title, title_fontsize=8)
    vals = [value(q) for _, q, _, _ in rows]
    xs = range(len(vals)) if isinstance(vals[0], str) else vals
    axs[1].plot(xs, [e["metrics"]["runout"] for *_, e in rows], "o-", label="runout of the toe [m]")
    axs[1].plot(xs, [e["metrics"]["clay_front_p1"] for *_, e in rows], "s-",
                label="clay front, 1st percentile x [m]")
    axs[1].axhspan(70, 90, color="orange", alpha=0.15, label="paper: clay at rest, x = 70–90 m")
    if isinstance(vals[0], str):
        axs[1].set_xticks(list(xs))
        axs[1].set_xticklabels(vals)
    axs[1].set_xlabel(title)
    axs[1].legend(fontsize=7)
    fig.suptitle(f"sensitivity to {title}", fontsize=10)
    fig.tight_layout()

# %% [markdown]
# ## 6. Against the paper's Section 3.3 narrative
#
# The quantities the narrative below refers to, from the default run's kept states
# (t = 0, 2.9, 5.8, 9.0 s and the end): "plastic" is equivalent plastic strain
# above 0.1; the sand "under the face" is the sand that started at x = 100–150 m
# above sea level; "the beach" is the sand that started seaward of x = 92 m; "the
# upper slope" the sand that started at x = 130–150 m.

# %%
s0 = res.snaps[min(res.snaps)]
clay0 = b0.material == geo.CLAY
x0, z0 = s0["pos"][:, 0], s0["pos"][:, 1]
face = (~clay0) & (x0 > 100) & (x0 < 150) & (z0 > 0)
for t in sorted(res.snaps)[1:]:
    s = res.snaps[t]
    d = np.hypot(*(s["pos"] - s0["pos"]).T)
    pl = s["eps_p"] > 0.1
    print(f"t = {t:4.2f} s: clay displacement median {np.median(d[clay0]):5.1f} m, sand under the "
          f"face {np.median(d[face]):4.2f} m | plastic: clay {int((pl & clay0).sum())} of "
          f"{int(clay0.sum())}, sand {int((pl & ~clay0).sum())} of {int((~clay0).sum())} "
          f"(beach {int((pl & ~clay0 & (x0 < 92)).sum())}, upper slope "
          f"{int((pl & ~clay0 & (x0 > 130) & (x0 < 150)).sum())})")

# %% [markdown]
# Point by point, as seen in the full-resolution default run (figures and numbers
# above; `casestudy/README.md` records them), with pympm's default contact
# (colour-gradient normals, `detect="domains"`, `min_share` 0.03).  The geometry is
# the *second revision* of the reconstruction (`data/README.md`): a clay body over
# the whole face on a tri-linear clay–sand interface (8° under the sand apron, 24°
# under the face, 60° at the back) cropping out on the apron at x = 93 m.  The
# natural density 1900 kg/m³ stands (0.92 m in 3 s); the slide starts at
# 2 281 kg/m³ (1.20 × the paper's ρ0; trigger bisection) and runs at the density
# found by the runout bisection, 3 560 kg/m³ (1.87 ×).  Section 7 compares the
# contact settings.
#
# 1. *Slip starts at the interface* — **yes, but the sand under the clay follows
#    later.** At 2.9 s the clay has moved 6.6 m (median) while the sand under the
#    face has moved 0.71 m: the clay slips on the sand.  255 of the 10 136 sand
#    points are plastic at 2.9 s (113 of them at the upper slope; earlier contact
#    128), and the clay yields through most of its body (509 of 820 points), more
#    than the paper's "some plastic deformations taking place in the clay".  The
#    sand's deformation does not stay "of little importance": the sand under the
#    face moves 2.1 m (median) by 5.8 s and 4.1 m by the end (earlier contact 0.24
#    and 0.15 m), and 3 581 sand points are plastic at the end (earlier 885).
# 2. *The clay slides down over the sand* — **yes**: its front (1st percentile)
#    moves from 100.1 m to 98.3 m by 2.9 s and passes the toe of the slope
#    (x = 90 m) at 5.75 s (the runout bisection asks for 5.8 s, so this is by
#    construction of the density, not a result).
# 3. *Sand at the beach deforms plastically and helps stop the slide* — **yes, and
#    more than that**: plastic beach sand grows from none at 2.9 s to 143 points at
#    5.8 s, 903 at 9.0 s and 1 105 at the end.  The clay pushes the beach sand ahead
#    of it into a mound up to about 10 m high at x ≈ 50–70 m, and the beach heaves
#    by about 1 m as far out as x ≈ 24 m.  The sliding kinetic energy is 45 % of its
#    peak at 2.9 s, 88 % at 5.8 s (peak at 4.70 s) and still 59 % at 9.0 s.
# 4. *Plastic zone in the sand at the upper slope (x = 130–150 m), between 5.8 and
#    9.0 s* — **yes, starting earlier**: 113 plastic sand points there at 2.9 s,
#    378 at 5.8 s, 497 at 9.0 s, 519 at the end, under the 60° back left exposed by
#    the clay; the crest metric retreats 34.2 m (the scarp at the clay's back and
#    that sand), against 7.3 m in the post-slide reconstruction.
# 5. *Clay at rest between x = 70 and 90 m, after about 9 s* — **at the seaward
#    edge of the range, 2.3 s late**: the stop criterion is met at 11.30 s; at rest
#    the front is at 70.8 m (1st percentile; seaward-most clay point 66.6 m).  The
#    deposit is not the paper's, though: the toe of the surface (where it rises
#    0.5 m above the settled one) is the beach heave at x = 23 m, a runout of
#    68.4 m (the reconstruction: 20.1 m); the RMS misfit to the post-slide
#    reconstruction is 4.30 m (the pre-slide profile: 4.94 m; earlier contact
#    2.32 m); the area below the surface grows 4.1 % and the particle area
#    Σ V0 det F 15.5 %: 915 sand points are past the cut-off, and 13 isolated ones
#    at the clay's base inflate to det F > 10 (largest void ratio 766; section 7).
#    The "newly formed interface with an inclination opposite to the original
#    slope" was not checked.
#
# What differs and why: with the default contact the slide starts at 1.20 × the
# natural density (2 281 kg/m³, against 2 615 with the earlier contact) and reaches
# the beach by 5.8 s at 1.87 × (3 560 kg/m³, against 4 466), still well above a
# saturated clay (≈ 2 100–2 300 kg/m³).  Both densities come down because of
# `min_share` = 0.03 (section 7): with the default normals and detection but
# `min_share` = 0 they are 2 615 and 4 413 kg/m³.  The clay does not pass into
# the intact sand and no cut-off point falls through it, but cut-off points at the
# clay's base still inflate.  The reconstruction's interface was chosen among a
# few variants (data/README.md) on its behaviour at 1900 kg/m³ with the earlier
# contact and its size, not on the final position; the slide density was chosen by
# a criterion that uses the paper's 5.8 s; the final position, stop time, runout
# and misfit are results.

# %% [markdown]
# ## 7. The earlier contact and the default one
#
# The figures of this case study up to the contact revision were measured with
# `pympm.Contact(..., normals="hierarchy", detect="velocity", min_share=0)`: York
# mass-gradient master–slave normals, contact wherever both bodies have mass at a
# node and approach.  pympm's defaults are now `normals="colour"` (the density
# gradient of the particle positions smoothed by a radial kernel, independent of
# the grid's orientation), `detect="domains"` (contact only where the bodies'
# particle domains touch along the normal; a body none of whose domains the normal
# line crosses is measured by all its domains within 2.5 h) and `min_share=0.03` (a
# body with less than 3 % of a node's mass takes no part in contact there).  An
# intermediate default, `min_share=0.2`, opened this interface: the natural density
# slid, and isolated cut-off sand points fell through the dense sand
# (`casestudy/README.md`).  The earlier contact slid 10–20 % short on interfaces at
# 15–45° to the grid; this interface dips 8, 24 and 60°.
# `slide.Params(normals="hierarchy", detect="velocity", min_share=0.0)` runs the
# earlier setting.
#
# Below, the **earlier figures are quoted constants** (measured with the same code
# and procedure otherwise, full resolution, `casestudy/README.md`); the
# **default's figures are this notebook's own** (sections 2–5).  A third column,
# measured likewise and quoted: the default normals and detection with
# `min_share = 0`.  The same-density rows are the sensitivity variants of
# section 5.  Leak checks, in the final state: the nearest sand point to any clay
# point, and apart the nearest point of the intact sand (body 1) and of the
# cut-off bodies (the lattice spacing is 0.83 m); the lowest point of the cut-off
# bodies (loose sand); the deepest cut-off point below the top of the intact sand
# in its column (2.5 m wide: a point that fell through the sand ends deep below it;
# one cut at depth started there); the largest det F.

# %%
OLD = {  # normals="hierarchy", detect="velocity", min_share=0 (full resolution, measured)
    "trigger density [kg/m³]": 2615.0, "runout density [kg/m³]": 4466.0,
    "clay front at 2.9 / 5.8 s [m]": (98.8, 89.9), "clay front passes the toe [s]": 5.80,
    "stop [s]": 9.75, "clay front at rest, 1st percentile [m]": 77.9,
    "seaward-most clay point [m]": 73.8, "runout of the toe [m]": 27.8,
    "crest retreat [m]": 21.3, "RMS misfit [m]": 2.32, "RMS, settlement removed [m]": 2.08,
    "area below the surface [%]": 2.02, "particle area Σ V0 det F [%]": 1.41,
    "points past the cut-off": 324, "largest void ratio": 3.13,
    "nearest sand to a clay point [m]": 0.24, " of the intact sand (body 1) [m]": 0.49,
    " of the cut-off sand [m]": 0.24, "lowest cut-off point z [m]": -1.4,
    "deepest cut-off point below the sand's top [m]": 3.3, "largest det F": 2.8}
NOMIN = {  # colour, domains, min_share 0 (full resolution, measured)
    "trigger density [kg/m³]": 2615.0, "runout density [kg/m³]": 4413.0,
    "clay front at 2.9 / 5.8 s [m]": (98.6, 89.8), "clay front passes the toe [s]": 5.80,
    "stop [s]": 11.60, "clay front at rest, 1st percentile [m]": 70.6,
    "seaward-most clay point [m]": 68.9, "runout of the toe [m]": 56.9,
    "crest retreat [m]": 29.5, "RMS misfit [m]": 3.68, "RMS, settlement removed [m]": 3.49,
    "area below the surface [%]": 3.19, "particle area Σ V0 det F [%]": 3.15,
    "points past the cut-off": 467, "largest void ratio": 8.48,
    "nearest sand to a clay point [m]": 0.28, " of the intact sand (body 1) [m]": 0.64,
    " of the cut-off sand [m]": 0.28, "lowest cut-off point z [m]": -6.0,
    "deepest cut-off point below the sand's top [m]": 4.5, "largest det F": 6.3}


def leak(r):
    """Leak checks of a run's final state: nearest sand point to a clay point (all
    sand, the intact sand body 1, the cut-off bodies), the lowest cut-off point,
    the deepest cut-off point below the top of body 1 in its 2.5 m column, and the
    largest det F."""
    fs = L.final_state(r)
    pos, mat, body = fs["pos"], fs["material"], fs["snap"]["body"]
    cl = pos[mat == geo.CLAY]

    def nearest(sel):
        s = pos[sel]
        return (min(float(np.sqrt(((s - x) ** 2).sum(1)).min()) for x in cl)
                if sel.any() and len(cl) else float("nan"))

    cut = body >= 2
    s1 = pos[body == 1]
    deep = max((float(s1[np.abs(s1[:, 0] - x) < 1.25, 1].max() - z) for x, z in pos[cut]
                if (np.abs(s1[:, 0] - x) < 1.25).any()), default=float("nan"))
    return {"all": nearest(mat != geo.CLAY), "body1": nearest(body == 1), "cut": nearest(cut),
            "zcut": float(pos[cut, 1].min()) if cut.any() else float("nan"), "deep": deep,
            "Jmax": float(np.max(fs["vol"] / fs["vol0"]))}


hd = res.history
sand = b0.material == geo.SAND
sfin = res.snaps[max(res.snaps)]
fr = [float(hd["clay_front"][int(np.argmin(abs(hd["t"] - tt)))]) for tt in (2.9, 5.8)]
lk = leak(res)
NEW = {"trigger density [kg/m³]": (f"<= {RHO:.0f} (slides)" if trig["met_at_low_end"] else RHO),
       "runout density [kg/m³]": RHO_RUN, "clay front at 2.9 / 5.8 s [m]": tuple(fr),
       "clay front passes the toe [s]": tb, "stop [s]": float(hd["t"][-1]),
       "clay front at rest, 1st percentile [m]": M["clay_front_p1"],
       "seaward-most clay point [m]": M["clay_front_min"], "runout of the toe [m]": M["runout"],
       "crest retreat [m]": M["crest_retreat"], "RMS misfit [m]": M["rms_run_vs_survey"],
       "RMS, settlement removed [m]": M["rms_corr_vs_survey"],
       "area below the surface [%]": 100 * M["area_change"],
       "particle area Σ V0 det F [%]": 100 * M["particle_area_change"],
       "points past the cut-off": int((sfin["cut"] > 0).sum()),
       "largest void ratio": float(np.nanmax(sfin["e"][sand])),
       "nearest sand to a clay point [m]": lk["all"], " of the intact sand (body 1) [m]": lk["body1"],
       " of the cut-off sand [m]": lk["cut"], "lowest cut-off point z [m]": lk["zcut"],
       "deepest cut-off point below the sand's top [m]": lk["deep"], "largest det F": lk["Jmax"]}
print(("QUICK MODE: the default column is the coarse grid, the others full resolution\n"
       if QUICK else ""))
print(f"{'quantity':48s} {'earlier contact':>16s} {'default contact':>16s} {'min_share 0':>12s}")
for k in OLD:
    print(f"{k:48s} {fmt(OLD[k], 2):>16s} {fmt(NEW[k], 2):>16s} {fmt(NOMIN[k], 2):>12s}")

# %% [markdown]
# The same density with the three contact settings (section 5's variants): what the
# contact alone does at the default's slide-run density (nearest: clay to the intact
# sand / to the cut-off sand; deep: deepest cut-off point below the sand's top).

# %%
print(f"at {RHO_RUN:.0f} kg/m³:")
print(f"{'contact':18s} {'stop':>6s} {'ended':>8s} {'clay x1%':>8s} {'runout':>7s} {'RMS':>6s} {'cut':>5s} "
      f"{'near b1':>7s} {'near cut':>8s} {'z cut':>6s} {'deep':>5s} {'max J':>7s}")
for label, q, r, e in SENS:
    if label in ("default", "old contact", "min_share = 0"):
        m = e["metrics"]
        x = leak(r)
        name = {"default": "default", "old contact": "earlier contact"}.get(label, label)
        print(f"{name:18s} {r.history['t'][-1]:6.2f} {r.stopped if not r.failure else 'FAILED':>8s} "
              f"{m['clay_front_p1']:8.1f} {m['runout']:7.1f} {m['rms_run_vs_survey']:6.2f} "
              f"{r.history['n_cut'][-1]:5d} {x['body1']:7.2f} {x['cut']:8.2f} {x['zcut']:6.1f} "
              f"{x['deep']:5.1f} {x['Jmax']:7.1f}")

# %% [markdown]
# Reading (full resolution; `casestudy/README.md` has the measurements behind it):
# the densities come down with the default contact, and `min_share = 0.03` does it:
# with `min_share = 0` the colour normals and the domain detection give the earlier
# trigger (2 615 kg/m³) and nearly the earlier runout density (4 413 against
# 4 466).  With 0.03 a body with less than 3 % of a node's mass is left out of that
# node's contact (at 1900 kg/m³ after 3 s, 100 contact nodes against 166 with
# `min_share = 0`), the trigger falls to 2 281 kg/m³ (1.20 ×) and the runout
# density to 3 560 kg/m³ (1.87 ×), still above a saturated clay (≈ 2 300).
#
# **The bodies do not interpenetrate**: at the end the clay keeps 0.94 m from the
# intact sand (the lattice spacing is 0.83 m; earlier contact 0.49 m), and no
# cut-off point has sunk into the sand (the deepest lies 4.8 m below the sand's top
# in its column, and it was cut deeper than that); the lowest is at z = −5.0 m,
# beach sand pushed down 1.3 m.  (With `min_share = 0.2` one fell from the
# interface to 16 m below the beach, and another ended 34 m below the sand's top.)
# **The cut-off sand still misbehaves**: clay points come within 0.05 m of cut-off
# points (earlier contact 0.24 m), and 13 isolated cut-off points at the clay's
# base inflate to det F > 10 (largest 511), which is most of the +15.5 % particle
# area (660 of 1 170 m²).  The slide is also a different one: the sand under the
# clay moves and yields (4.1 m median, 3 581 plastic sand points at the end,
# against 0.15 m and 885), the beach sand is pushed into a mound ahead of the clay,
# and the deposit fits the reconstruction worse (RMS 4.30 m against 2.32 m).  The
# runout criterion is again not monotonic near its answer: the front at 5.8 s is
# 90.6 m at 3 211 kg/m³ but 91.5 m at 3 443 and 90.9 m at 3 501.

# %% [markdown]
# ## Run time

# %%
WALL["total (this notebook)"] = time.perf_counter() - T_START
for k, v in WALL.items():
    print(f"{k:32s} {v:7.1f} s")
print(f"default case (initial stress + slide incl. output): "
      f"{WALL['initial stress'] + res.wall:.1f} s on {P.scene.threads or 'default'} thread(s): "
      f"initial stress {WALL['initial stress']:.1f} s, slide stepping {WALL['slide (stepping)']:.1f} s, "
      f"HDF5 output {WALL['slide (HDF5 output)']:.1f} s; CPU time of this process "
      f"{CPU['initial stress'] + CPU['slide']:.1f} s (initial stress {CPU['initial stress']:.1f} s, "
      f"slide {CPU['slide']:.1f} s)")
print(f"load average at the end: {os.getloadavg()[0]:.2f} (1 min) on {os.cpu_count()} cores")
