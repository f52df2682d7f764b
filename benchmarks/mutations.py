"""Hand mutation testing: does the test suite catch the bugs it exists for?

Each mutation below changes one thing in a copy of the tree (never the checkout itself),
runs the tests named for it, and counts it *killed* when they fail. A survivor is a
behaviour no test pins down. The list is the record (issue #21, item 9): rerun it after a
change, add a mutation with every bug found.

    python benchmarks/mutations.py                 # all, table on stdout + benchmarks/mutations.md
    python benchmarks/mutations.py --only api-     # the ones whose id starts so

Mutations of the hashed physics modules change the code version; their tests are chosen
so that they fail on the behaviour, not on a stale dataset.
"""
from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutation:
    id: str
    file: str
    old: str = ""          # text replaced (must occur exactly once) …
    new: str = ""
    json_edit: tuple = ()  # … or a JSON edit: (path of keys/indices, new value)
    tests: tuple = field(default_factory=tuple)
    why: str = ""


def _iso(range_index, cls, lo, hi):
    return (("ranges_mm", range_index, "holes", cls), [lo, hi])


T_HAND = "tests/test_by_hand.py"
T_TRUST = "tests/test_trust.py"
#: The test of the named-folder protocol (highfi.io.named_folder), which most of its mutants meet.
T_NAMED_FOLDER = ("tests/test_cli.py::test_a_named_folder_replaces_only_its_own_files",)
MUTATIONS = [
    # ISO 286 (advisor/iso286.json)
    Mutation("iso-D-EI-100to80", "advisor/iso286.json", json_edit=_iso(0, "D8", 80, 126),
             tests=(T_HAND + "::test_every_shipped_hole_class_against_iso_286_by_hand",), why="fundamental deviation D"),
    Mutation("iso-IT8-46to40", "advisor/iso286.json", json_edit=_iso(1, "H8", 0, 40),
             tests=(T_HAND + "::test_every_shipped_hole_class_against_iso_286_by_hand",), why="IT8 over 65–80"),
    Mutation("iso-R7-80-100", "advisor/iso286.json", json_edit=_iso(2, "R7", -71, -36),
             tests=(T_HAND + "::test_every_shipped_hole_class_against_iso_286_by_hand",), why="Δ of R7"),
    Mutation("iso-J6-80", "advisor/iso286.json", json_edit=_iso(2, "J6", -6, 13),
             tests=(T_HAND + "::test_every_shipped_hole_class_against_iso_286_by_hand",), why="tabulated J6"),
    Mutation("iso-h5-80", "advisor/iso286.json", json_edit=(("ranges_mm", 2, "shafts", "h5"), [-13, 0]),
             tests=(T_HAND + "::test_every_shipped_hole_class_against_iso_286_by_hand",), why="h5 = IT5 over 80"),
    # API 684 margins (highfi/api684.py)
    Mutation("api-cap-16to15", "highfi/api684.py", "min(16.0, base)", "min(15.0, base)",
             tests=(T_HAND + "::test_api684_margins_at_their_bounds",)),
    Mutation("api-af-2.5to3", "highfi/api684.py", "if af < CRITICAL_AF:", "if af < 3.0:",
             tests=(T_HAND + "::test_api684_margins_at_their_bounds",)),
    Mutation("api-cap-26to25", "highfi/api684.py", "min(26.0, 10.0 + base)", "min(25.0, 10.0 + base)",
             tests=(T_HAND + "::test_api684_margins_at_their_bounds",)),
    Mutation("api-above-10to9", "highfi/api684.py", "min(26.0, 10.0 + base)", "min(26.0, 9.0 + base)",
             tests=(T_HAND + "::test_api684_margins_at_their_bounds",)),
    Mutation("api-slope-17to16", "highfi/api684.py", "base = 17.0 * (1.0", "base = 16.0 * (1.0",
             tests=(T_HAND + "::test_api684_margins_at_their_bounds",)),
    # masses, modes, regimes
    Mutation("modes-ring-mass-x2", "highfi/assembly.py", "[p[kern.P_MO]] * 3", "[2 * p[kern.P_MO]] * 3",
             tests=(T_HAND + "::test_masses_by_hand",)),
    Mutation("assembly-ring-mass-x2", "highfi/assembly.py", "p[kern.P_MO] = b.outer_ring_mass_kg(params.ring_material)",
             "p[kern.P_MO] = 2 * b.outer_ring_mass_kg(params.ring_material)", tests=(T_HAND + "::test_masses_by_hand",)),
    Mutation("floating-delta-not-half", "highfi/modes.py", "0.5 * clearance_m > params.dynamics.unbalance_kg_m",
             "clearance_m > params.dynamics.unbalance_kg_m",
             tests=(T_HAND + "::test_floating_rule_at_twice_the_mass_eccentricity",)),
    Mutation("floating-always-lifts", "highfi/modes.py",
             "params.dynamics.unbalance_kg_m * omega ** 2 > ring_bore_load_N(params))", "True)",
             tests=(T_HAND + "::test_floating_rule_at_twice_the_mass_eccentricity",)),
    # quality gates, noise, acquisition
    Mutation("gate-coverage-lo", "surrogate/evaluate.py", "COVERAGE_RANGE = (0.90, 0.98)",
             "COVERAGE_RANGE = (0.89, 0.98)", tests=(T_HAND + "::test_gate_boundaries",)),
    Mutation("gate-coverage-hi", "surrogate/evaluate.py", "COVERAGE_RANGE = (0.90, 0.98)",
             "COVERAGE_RANGE = (0.90, 0.99)", tests=(T_HAND + "::test_gate_boundaries",)),
    Mutation("gate-r2", "surrogate/evaluate.py", "R2_MIN = 0.95", "R2_MIN = 0.94", tests=(T_HAND + "::test_gate_boundaries",)),
    Mutation("latent-sd-with-noise", "surrogate/gp_posterior.py",
             "return mean, np.sqrt(np.clip(var - self.white, 0.0, None)) * self.y_scale",
             "return mean, np.sqrt(var + self.local_noise_var(Xs)) * self.y_scale",
             tests=(T_HAND + "::test_latent_sd_leaves_the_run_noise_out",)),
    Mutation("refine-edge-smallest-sd", "advisor/refine.py", "idx = select(edges, sd, n_edge, box)",
             "idx = select(edges, -sd, n_edge, box)", tests=(T_HAND + "::test_edge_picks_take_the_largest_latent_sd",)),
    Mutation("refine-edge-share", "advisor/refine.py", "EDGE_SHARE = 0.25", "EDGE_SHARE = 0.5",
             tests=(T_HAND + "::test_edge_picks_take_the_largest_latent_sd",)),
    # model files and provenance
    Mutation("persist-no-file-hash", "surrogate/persist.py", "if sha256_file(f) != digest:", "if False:",
             tests=(T_TRUST + "::test_a_flipped_weight_byte_is_refused",)),
    Mutation("persist-no-card-digest", "surrogate/persist.py", 'if card.get("card_sha256") != _card_digest(card):',
             "if False:", tests=("tests/test_hardening.py::test_any_edit_of_a_model_directory_is_refused",)),
    Mutation("persist-no-pin", "surrogate/persist.py", 'if model.card_.get("card_sha256") != REFERENCE_CARD_SHA256:',
             "if False:", tests=(T_TRUST + "::test_a_re_digested_y_mean_is_tampering_and_is_caught",)),
    Mutation("persist-no-structure-check", "surrogate/persist.py", "    _check_card_structure(card, path)\n", "",
             tests=(T_TRUST + "::test_a_re_digested_card_of_the_wrong_structure_is_refused",)),
    Mutation("model-out-foreign-files", "surrogate/persist.py",
             "    if foreign or any((out / n).is_dir() for n in present):", "    if False:",
             tests=(T_TRUST + "::test_model_directory_with_a_foreign_file_is_not_replaced",)),
    Mutation("model-out-any-folder", "surrogate/persist.py",
             'if not isinstance(card, dict) or card.get("schema") != MODEL_SCHEMA or not isinstance(card.get("files"), dict):',
             "if False:", tests=(T_TRUST + "::test_train_refuses_a_folder_that_is_not_a_model_and_keeps_it",)),
    Mutation("ungated-passes", "advisor/request.py",
             'return {"gates_passed": False, "gate_status": "never judged",',
             'return {"gates_passed": True, "gate_status": "never judged",',
             tests=(T_TRUST + "::test_a_model_trained_without_holdout_is_not_advice",)),
    # files and processes
    Mutation("origins-no-state", "surrogate/pipeline.py", ' and entry.get("state") == "ready"\n', "\n",
             tests=(T_TRUST + "::test_a_kill_before_the_copy_is_not_taken_for_the_copy",)),
    Mutation("origins-no-hash", "surrogate/pipeline.py", 'entry.get("sha256") == digest and ', "",
             tests=(T_TRUST + "::test_a_kill_between_copy_and_record_cannot_promote_the_other_dataset",)),
    Mutation("link-replaced", "highfi/io.py", "        return Path(os.path.realpath(p))\n", "",
             tests=(T_TRUST + "::test_dataset_written_through_a_symlink_keeps_the_link",)),
    Mutation("workers-orphaned", "highfi/runner.py", "initializer=_die_with_parent,", "initializer=None,",
             tests=(T_TRUST + "::test_workers_die_when_their_parent_is_killed",)),
    Mutation("speeds-unlimited", "highfi/domain.py", '"speeds": 1000,', '"speeds": 10 ** 9,',
             tests=(T_TRUST + "::test_speed_lists_are_limited",)),
    Mutation("service-nested-500", "advisor/service/schemas.py", "except (ValueError, RecursionError):   # not JSON",
             "except ValueError:   # not JSON", tests=(T_TRUST + "::test_deeply_nested_body_is_a_422_in_the_error_shape",)),
    Mutation("stranded-old-cleaned", "highfi/io.py", '        if kind == "old" and not os.path.lexists(t):\n            continue\n',
             "", tests=(T_TRUST + "::test_a_stranded_previous_model_is_put_back_not_cleaned",)),
    Mutation("workers-die-at-forkserver", "highfi/runner.py", "    if not pid_alive(parent_pid):   # the creator died",
             "    if os.getppid() != parent_pid:   # the creator died",
             tests=(T_TRUST + "::test_workers_of_other_start_methods_run_and_die_with_their_creator",)),
    Mutation("working-copy-through-link", "surrogate/pipeline.py", "    if dst.is_symlink():", "    if False:",
             tests=(T_TRUST + "::test_a_symlinked_working_copy_is_refused_and_left_alone",)),
    Mutation("out-dot-accepted", "surrogate/persist.py", 'if out.name in ("", ".", "..") or Path(os.path.abspath(out)) == Path.cwd():',
             "if False:", tests=(T_TRUST + "::test_out_dot_is_refused_before_training",)),
    Mutation("margin-on-critical-basis", "highfi/api684.py",
             "return speed_rpm / (1 + above / 100.0), speed_rpm / (1 - min(below, 99.0) / 100.0)",
             "return speed_rpm * (1 - above / 100.0), speed_rpm * (1 + below / 100.0)",
             tests=(T_HAND + "::test_exclusion_zone_on_the_operating_speed_basis",)),
    Mutation("one-bin-window", "advisor/optimize.py", "MIN_WINDOW_BINS = 2", "MIN_WINDOW_BINS = 1",
             tests=(T_HAND + "::test_one_speed_bin_is_no_window_and_a_required_range_keeps_the_widest",)),
    Mutation("tighter-at-one-end", "advisor/bands.py",
             " and c.initial_band_mm[1] <= hi + 1e-9]", "]",
             tests=(T_HAND + "::test_the_next_tighter_fit_is_tighter_at_both_ends",)),
    # physics
    Mutation("harmonic-amplitude-half", "highfi/metrics.py", "amps = 2.0 * np.abs((x * w) @ phasors.T) / w.sum()",
             "amps = np.abs((x * w) @ phasors.T) / w.sum()",
             tests=("tests/test_highfi_dynamics.py::test_harmonics_of_synthetic_signal",)),
    Mutation("clearance-ring-growth-sign", "highfi/thermal.py",
             "return d0 + pedestal_growth_m(temperature_K, params) - ring_growth_m(t_ring, params)",
             "return d0 + pedestal_growth_m(temperature_K, params) + ring_growth_m(t_ring, params)",
             tests=("tests/test_thermal.py",)),
    Mutation("criterion-default-flexible", "advisor/limits.json", json_edit=(("default_class",), "group2-flexible"),
             tests=("tests/test_advisor.py::test_default_main_job_has_a_window_that_the_high_fidelity_model_confirms",),
             why="the default criterion is group 2 on a rigid support (2.8 mm/s)"),
    Mutation("design-machine-g40", "advisor/machine.py", '"balance_grade_mm_s": (2.5,', '"balance_grade_mm_s": (40.0,',
             tests=("tests/test_advisor.py::test_default_main_job_has_a_window_that_the_high_fidelity_model_confirms",),
             why="the advice's default machine is balanced to G 2.5"),
    Mutation("impacts-default-unlimited", "advisor/advise.py",
             "impacts = SEATED_IMPACTS_PER_S if req.max_impacts_per_s is None else req.max_impacts_per_s",
             "impacts = req.max_impacts_per_s",
             tests=("tests/test_advisor.py::test_default_main_job_has_a_window_that_the_high_fidelity_model_confirms",),
             why="by default the ring must stay seated"),
    Mutation("creep-not-judged", "advisor/advise.py",
             "return None if req.outer_ring_pinned or not math.isfinite(n) else n",
             "return None",
             tests=("tests/test_advisor.py::test_the_condition_of_rotation_is_a_constraint_unless_the_ring_is_pinned",),
             why="a loose ring under a rotating load creeps"),
    Mutation("creep-interference-creeps", "advisor/problem.py",
             "(self.fine[None, :, None] <= self.load_rotation_rpm) | (gap[:, None, :] <= 0.0)",
             "(self.fine[None, :, None] <= self.load_rotation_rpm) | (gap[:, None, :] <= 0.0) & False",
             tests=("tests/test_advisor.py::test_the_condition_of_rotation_is_a_constraint_unless_the_ring_is_pinned",),
             why="a ring held by interference cannot creep"),
    Mutation("creep-pinned-alone-only", "advisor/diagnose.py", "    if also:\n        out[\"with_outer_ring_pinned\"] = also\n",
             "",
             tests=("tests/test_advisor.py::test_the_condition_of_rotation_inside_the_range_sets_the_high_edge_and_the_finer_grade_works",),
             why="pinning plus another relaxation must be offered when pinning alone is not enough"),
    Mutation("creep-grade-rounded-up", "advisor/diagnose.py", "round(math.floor(g / e + 1e-9) * e, 10)",
             "round(math.ceil(g / e - 1e-9) * e, 10)",
             tests=("tests/test_advisor.py::test_the_condition_of_rotation_inside_the_range_sets_the_high_edge_and_the_finer_grade_works",),
             why="the grade offered must suffice: rounded down"),
    Mutation("design-default-every-input", "advisor/describe.py",
             '"design_defaults": {k: DESIGN_MACHINE[k][1] for k in design_inputs if k in DESIGN_MACHINE}}',
             '"design_defaults": {k: DESIGN_MACHINE[k][1] for k in DESIGN_MACHINE}}',
             tests=("tests/test_machine.py::test_a_config_keeps_the_design_machine_for_what_it_omits",),
             why="a grade the user gave is not 'the default'"),
    Mutation("config-omitted-grade-g40", "advisor/machine.py", "if name in names and MACHINE_INPUTS[name].field not in fields}",
             "if False}", tests=("tests/test_machine.py::test_a_config_keeps_the_design_machine_for_what_it_omits",)),
    Mutation("config-ignores-the-models-machine", "highfi/domain.py",
             "            if name not in set(read_inputs) and m.field not in fields_set}", "            if False}",
             tests=("tests/test_machine.py::test_a_config_keeps_the_design_machine_for_what_it_omits",)),
    Mutation("build-no-bore-targets", "advisor/build.py", '(MAIN_TARGET, *BORE_TARGETS), progress=None)',
             '(MAIN_TARGET,), progress=None)', tests=("tests/test_build.py::test_build_refuses_a_model_that_fails_the_gates",)),
    Mutation("creep-pin-ignored", "advisor/service/routes/advise.py",
             "outer_ring_pinned=body.outer_ring_pinned,", "",
             tests=("tests/test_machine.py::test_the_bore_limits_reach_the_advice_from_the_cli_and_http",)),
    # issues #23 / #24 / #25: both branches, the sticking contact, the machine, the bore
    Mutation("branches-no-orbit-starts", "highfi/branches.py", "    if runs[\"rest\"].op.clearance_m > 0.0:",
             "    if False:", tests=("tests/test_branches.py::test_large_orbit_start_finds_the_upper_branch",)),
    Mutation("branches-keep-transients", "highfi/branches.py",
             "return first == 0.0 or second >= SUSTAINED_RATIO * first", "return True",
             tests=("tests/test_branches.py::test_a_decaying_start_is_not_a_branch",)),
    Mutation("modes-no-stick-stiffness", "highfi/modes.py", "            _stick_on_bore(asm, p, q, dq)\n",
             "            pass\n",
             tests=("tests/test_modes.py::test_resting_ring_modes_do_not_depend_on_the_friction_regularisation",)),
    # named outputs: replace only what fitadvisor wrote (this round)
    Mutation("named-output-always-replaceable", "highfi/io.py", "    state = recorded_state(p)\n    if state",
             "    return True\n    state = recorded_state(p)\n    if state",
             tests=("tests/test_cli.py::test_named_outputs_replace_only_what_fitadvisor_wrote",)),
    Mutation("query-output-not-recorded", "surrogate/cli.py", "            with named_output(output_file):",
             "            with open(\"/dev/null\"):",
             tests=("tests/test_cli.py::test_named_outputs_replace_only_what_fitadvisor_wrote",)),
    Mutation("folder-outputs-unprotected", "highfi/io.py",
             "            stack.enter_context(named_output(Path(folder) / name))", "            pass",
             tests=("tests/test_cli.py::test_a_folder_output_killed_between_two_files_keeps_the_first_ours",)),
    Mutation("named-output-recorded-after-rename-only", "highfi/io.py",
             "        if record is not None:\n            record.before(sha256_file(tmp_path))\n", "",
             tests=("tests/test_cli.py::test_a_named_output_killed_midway_stays_ours",)),
    # a command's own folder: replicate --out, pipeline/refine --work-dir (round 32)
    Mutation("named-folder-unprotected", "highfi/io.py",
             "    return (os.path.abspath(target) in _NAMED_TARGETS or os.path.abspath(given.parent) in _NAMED_FOLDERS\n"
             "            or os.path.abspath(target.parent) in _NAMED_FOLDERS)",
             "    return os.path.abspath(target) in _NAMED_TARGETS",
             tests=T_NAMED_FOLDER),
    Mutation("named-folder-link-escapes", "highfi/io.py", " or os.path.abspath(given.parent) in _NAMED_FOLDERS\n", "\n",
             tests=T_NAMED_FOLDER),
    Mutation("legacy-folder-any-json", "highfi/io.py", "return (isinstance(data, dict) and set(keys) <= set(data)",
             "return (isinstance(data, dict)",
             tests=T_NAMED_FOLDER),
    Mutation("legacy-folder-despite-manifest", "highfi/io.py", "        if os.path.lexists(d / MANIFEST):\n            return\n",
             "", tests=T_NAMED_FOLDER),
    Mutation("legacy-adoption-in-memory", "highfi/io.py", "        if known:\n            _write_manifest(d, known)\n", "",
             tests=T_NAMED_FOLDER),
    Mutation("work-folder-not-checked-early", "highfi/io.py", "            if not replaceable(p):",
             "            if False:",
             tests=(T_TRUST + "::test_pipeline_and_refine_keep_a_users_files_in_their_work_folder",
                    "tests/test_cli.py::test_replicate_keeps_a_users_report_and_reruns_into_its_own_folder")),
    Mutation("work-folder-manifest-late", "highfi/io.py",
             "    _manifest(d)                       # an unreadable manifest is said now, not at the first write\n", "",
             tests=(T_TRUST + "::test_work_folders_refuse_at_entry_what_would_fail_after_the_work",)),
    Mutation("stale-temporaries-glob-unescaped", "highfi/io.py", 'glob(f".{glob.escape(t.name)}.*")', 'glob(f".{t.name}.*")',
             tests=(T_TRUST + "::test_stale_temporaries_of_a_name_with_glob_characters_spare_other_models",)),
    Mutation("model-out-in-work-folder", "surrogate/pipeline.py",
             '        check_apart_from(model_out, "--model-out", work_dir, WORK_FILES)\n', "        pass\n",
             tests=(T_TRUST + "::test_work_folders_refuse_at_entry_what_would_fail_after_the_work",)),
    Mutation("working-copy-any-campaign", "surrogate/pipeline.py",
             '            and _is_campaign(dst, entry.get("campaign") or _signature_of(src))):', "            ):",
             tests=(T_TRUST + "::test_another_commands_dataset_at_the_copys_name_is_not_taken_for_the_copy",)),
    Mutation("refine-model-out-in-work-folder", "advisor/refine.py",
             '    check_apart_from(model_out, "--model-out", work, WORK_FILES)\n', "",
             tests=(T_TRUST + "::test_work_folders_refuse_at_entry_what_would_fail_after_the_work",)),
    Mutation("stale-copy-regenerated-again", "surrogate/pipeline.py",
             '        origins[name] = {**origins[name], "campaign": campaign_signature(', '        origins[name] = {**origins[name], "_": (',
             tests=(T_TRUST + "::test_a_copy_regenerated_for_new_physics_code_is_resumed_not_regenerated_again",)),
    Mutation("manifest-link-followed", "highfi/io.py", "    if path.is_symlink() or not path.is_file():",
             "    if not path.is_file():",
             tests=("tests/test_cli.py::test_a_manifest_that_is_a_link_or_a_pipe_is_refused_not_followed",)),
    # the seated ring that slides (issue #23.2, this round)
    Mutation("modes-sliding-sticks", "highfi/modes.py",
             'return "sliding" if ring_slides(params, clearance_m, speed_rpm) else "resting"', 'return "resting"',
             tests=("tests/test_modes.py::test_stick_limit_by_hand",)),
    Mutation("modes-stick-limit-no-worst-angle", "highfi/modes.py", "(math.sqrt(1 + f * f) * U)", "U",
             tests=("tests/test_modes.py::test_stick_limit_by_hand",)),
    Mutation("modes-sliding-interpolated-in-inverse-delta", "highfi/modes.py",
             "x = x0 + (clearance_mm - d0) * (x1 - x0) / (d1 - d0)",
             "x = x0 + (1 / clearance_mm - 1 / d0) * (x1 - x0) / (1 / d1 - 1 / d0)",
             tests=("tests/test_modes.py::test_sliding_crossings_interpolate_between_the_mapped_clearances",)),
    Mutation("sliding-no-peak-offset", "advisor/critical.py", "SLIDING_PEAK_OFFSET = 0.20", "SLIDING_PEAK_OFFSET = 0.0",
             tests=("tests/test_advisor.py::test_a_window_above_a_sliding_critical_speed_keeps_the_peak_offset",)),
    Mutation("advisor-sliding-ignored", "advisor/critical.py", 'for regime in ("floating", "sliding", "resting", "bonded"):',
             'for regime in ("floating", "resting", "bonded"):',
             tests=("tests/test_advisor.py::test_the_condition_of_rotation_is_a_constraint_unless_the_ring_is_pinned",)),
    Mutation("features-machine-ignored", "surrogate/features.py", "(np.asarray(inputs[k], float) if k in extra else",
             "(np.asarray(inputs[k], float) if False else",
             tests=("tests/test_machine.py::test_a_better_balanced_rotor_is_predicted_quieter",)),
    Mutation("bore-force-limit-ignored", "advisor/problem.py",
             "                if limit is not None:\n                    up = self.bore.upper[target]",
             "                if limit is not None and target == RUNOUT:\n                    up = self.bore.upper[target]",
             tests=("tests/test_machine.py::test_the_bore_is_judged_and_can_bind",)),
    # this round: another pedestal, ISO 492, the preload, the figures
    Mutation("pedestal-same-temperature", "surrogate/equivalent.py", "        if out.any():", "        if False:",
             tests=("tests/test_pedestal.py::test_mapped_point_has_the_same_clearance_inside_the_box",)),
    Mutation("pedestal-features-given-params", "surrogate/model.py",
             "return physics_features(src, self.trained_params,",
             "return physics_features(src, self.params,",
             tests=("tests/test_pedestal.py::test_surrogate_answers_through_the_equivalent_point",)),
    Mutation("pedestal-yield-ignored", "advisor/pedestals.py",
             "    return replace(req, pedestal_stress_allowable_MPa=entry.yield_strength_MPa / PEDESTAL_SAFETY_FACTOR)",
             "    return req",
             tests=("tests/test_pedestal.py::test_advice_for_another_pedestal_and_the_side_by_side_table",)),
    Mutation("iso492-p5-50-80", "advisor/iso492.json", json_edit=(("ranges_mm", 1, "outer_ring", "P5"), [-8, 0]),
             tests=("tests/test_advisor.py::test_iso286_deviations_against_the_standard",), why="P5 = 0/−9 µm"),
    Mutation("preload-sin-for-cos", "advisor/preload.py", "max(raceway_contraction_m, 0.0) * math.cos(alpha)",
             "max(raceway_contraction_m, 0.0) * math.sin(alpha)",
             tests=("tests/test_advisor.py::test_preload_rise_of_the_angular_contact_bearing_by_hand",)),
    Mutation("bore-force-no-default", "advisor/advise.py",
             "return float(req.max_bore_force_N) if req.max_bore_force_N is not None else static_radial_load_rating_N(params)",
             "return float(req.max_bore_force_N) if req.max_bore_force_N is not None else None",
             tests=("tests/test_advisor.py::test_static_load_rating_by_its_definition_and_hertz_scaling",)),
    Mutation("static-rating-stribeck-4", "advisor/preload.py", "STRIBECK = 5.0", "STRIBECK = 4.0",
             tests=("tests/test_advisor.py::test_static_load_rating_by_its_definition_and_hertz_scaling",)),
    Mutation("campbell-no-bands", "highfi/plots.py",
             '                a.axvspan(lo, hi, color="C3", alpha=0.12, lw=0, label=None if banded else "API 684 exclusion")\n',
             "",
             tests=("tests/test_figures.py::test_campbell_one_panel_per_temperature_with_bands_labels_and_window",)),
    Mutation("friction-power-signed", "highfi/metrics.py",
             "return float(np.mean(np.abs(np.asarray(friction_force_N) * vt)))",
             "return float(np.mean(np.asarray(friction_force_N) * vt))",
             tests=(T_HAND + "::test_bore_friction_power_and_runout_of_a_ring_rolling_round_the_bore",),
             why="friction power is dissipated whatever the slip's direction"),
    Mutation("runout-radius-not-span", "highfi/metrics.py",
             "return float((proj.max(axis=1) - proj.min(axis=1)).max() * 1e6)",
             "return float(proj.max(axis=1).max() * 1e6)",
             tests=(T_HAND + "::test_bore_friction_power_and_runout_of_a_ring_rolling_round_the_bore",),
             why="a runout is a total indicator reading (span), not an eccentricity"),
    Mutation("step-up-at-the-speed", "highfi/branches.py", "STEP_UP_FROM_FRACTION = 0.8", "STEP_UP_FROM_FRACTION = 1.0",
             tests=("tests/test_branches.py::test_step_up_start_follows_the_upper_branch",),
             why="the step-up start must come from below the speed"),
    Mutation("runout-limit-ignored", "advisor/problem.py",
             "                limit = self.bore_limit_of(target, c)",
             "                limit = None if target == RUNOUT else self.bore_limit_of(target, c)",
             tests=("tests/test_machine.py::test_fretting_and_location_are_judged_with_their_sources",),
             why="the runout limit per ring class must constrain the window"),
    Mutation("workable-bore-limit-min", "advisor/problem.py",
             "return np.stack([values[:, sel].max(axis=1) for sel in self.bin_members()], axis=1)",
             "return np.stack([values[:, sel].min(axis=1) for sel in self.bin_members()], axis=1)",
             tests=("tests/test_machine.py::test_an_infeasible_bore_limit_says_the_lowest_that_works",),
             why="a bin needs every fine speed under the limit"),
    Mutation("missing-target-limit-accepted", "advisor/advise.py",
             "        if getattr(req, q.request_field, None) is not None and q.target not in have:",
             "        if False:",
             tests=("tests/test_machine.py::test_a_limit_on_a_target_the_surrogate_lacks_is_refused",)),
    Mutation("runout-default-not-iso492", "advisor/advise.py",
             "    return {cls: radial_runout_um(cls, diameter_mm) for cls in req.ring_classes}",
             "    return {cls: None for cls in req.ring_classes}",
             tests=("tests/test_machine.py::test_fretting_and_location_are_judged_with_their_sources",)),
    # the riding law (highfi/riding.py)
    Mutation("riding-chord-from-the-centre", "highfi/riding.py", "math.sqrt(h * (2.0 * c - h))", "math.sqrt(2.0 * c * h)",
             tests=("tests/test_riding.py", "tests/test_highfi_dynamics.py::test_the_loose_ring_rides_the_bore_bottom_along_the_chord_at_its_lift"), why="the half-chord at height h, not the parabola's"),
    Mutation("riding-lift-from-the-centre", "highfi/riding.py", "np.clip(z.max() + c, 0.0, 2.0 * c)",
             "np.clip(z.max(), 0.0, 2.0 * c)", tests=("tests/test_riding.py", "tests/test_highfi_dynamics.py::test_the_loose_ring_rides_the_bore_bottom_along_the_chord_at_its_lift"), why="the lift above the bore bottom"),
    Mutation("riding-exponent-unsorted", "highfi/riding.py", "    order = np.argsort(d)\n", "    order = np.arange(d.size)\n",
             tests=("tests/test_riding.py", "tests/test_highfi_dynamics.py::test_the_loose_ring_rides_the_bore_bottom_along_the_chord_at_its_lift"), why="exponents between neighbours in δ"),
    Mutation("riding-flat-slide-on-the-law", "highfi/riding.py", "0.0 if self.half_width_m == 0.0 else math.inf", "0.0",
             tests=("tests/test_riding.py", "tests/test_highfi_dynamics.py::test_the_loose_ring_rides_the_bore_bottom_along_the_chord_at_its_lift"), why="a ring sliding without lifting is off the law"),
    # the strict rules and what checks them (issue #23, round 33)
    Mutation("verify-from-rest", "advisor/verify.py", 'specs = ([RunSpec(float(t), float(n), float(c), branches="worst")',
             'specs = ([RunSpec(float(t), float(n), float(c), branches="rest")',
             tests=("tests/test_advisor.py::test_verify_reruns_every_point_on_the_worst_branch",),
             why="--verify on the worst branch"),
    Mutation("4b-one-peak-enough", "highfi/findings.py", "bool(m600) and len(shown) == len(m600))", "bool(shown))",
             tests=("tests/test_replication.py::test_full_replication_not_reproduced",),
             why="peaks at each critical speed"),
    Mutation("5b-one-ball-set", "highfi/findings.py",
             "hot = {t: max(reach(s) for s in groups[t]) for t in LARGE_CLEARANCE_K if t in groups}",
             "hot = {t: reach(groups[t][0]) for t in LARGE_CLEARANCE_K if t in groups}",
             tests=("tests/test_replication.py::test_strict_5b_reads_every_ball_set_at_500_and_600_K",),
             why="every ball set at the article's Figure 12 temperatures"),
    Mutation("report-first-line-loose", "highfi/replication.py", "findings reproduced under the strict rules\",",
             "findings reproduced\",", tests=("tests/test_replication.py::test_the_reports_first_line_is_the_strict_score",)),
    # Fresh mutants, issue #35.9: written without reading the tests (only the test names were
    # looked up afterwards, to pick the tests= of each)
    Mutation("fresh-af-boundary", "advisor/critical.py", "return c.amplification_factor >= CRITICAL_AF",
             "return c.amplification_factor > CRITICAL_AF",
             tests=("tests/test_rules.py::test_a_crossing_is_critical_from_af_2_5_exactly",
                    "tests/test_advisor.py::test_api684_margins"), why="AF = 2.5 exactly is a critical speed"),
    Mutation("fresh-actual-margin-basis", "advisor/critical.py", "(lo - above_ref) / lo * 100",
             "(lo - above_ref) / above_ref * 100",
             tests=("tests/test_advisor.py::test_window_keeps_the_margins_of_every_critical_speed",
                    "tests/test_by_hand.py::test_exclusion_zone_on_the_operating_speed_basis"),
             why="the actual margin in % of the operating speed, not of N_c"),
    Mutation("fresh-milp-width-dropped", "advisor/optimize.py", "objective = cp.sum(y) - _tie_scale(cost)",
             "objective = -_tie_scale(cost)",
             tests=("tests/test_advisor.py::test_milp_equals_brute_force",
                    "tests/test_rules.py::test_the_widest_admissible_run_wins_whatever_the_tie_break"),
             why="the widest window wins, the vibration only breaks ties"),
    Mutation("fresh-required-bins-one-more", "advisor/advise.py", "rv.required_speed_rpm[1] + step / 2 - 1e-9) - 1)",
             "rv.required_speed_rpm[1] + step / 2 - 1e-9))",
             tests=("tests/test_rules.py::test_the_required_range_maps_to_exactly_its_bins", "tests/test_by_hand.py::test_one_speed_bin_is_no_window_and_a_required_range_keeps_the_widest",),
             why="the required range's last bin, not the one after it"),
    Mutation("fresh-required-outside-range", "advisor/request.py", "if required[0] < n_lo or required[1] > n_hi:",
             "if required[0] < n_lo and required[1] > n_hi:",
             tests=("tests/test_rules.py::test_the_edges_of_the_advices_inputs", "tests/test_advisor.py::test_bad_requests", "tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse"),
             why="a required range sticking out at one end is refused"),
    Mutation("fresh-temperature-range-zero-width", "advisor/request.py", "if t_hi <= t_lo:", "if t_hi < t_lo:",
             tests=("tests/test_rules.py::test_the_edges_of_the_advices_inputs", "tests/test_advisor.py::test_bad_requests", "tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse"),
             why="T_min = T_max is no range"),
    Mutation("fresh-tmax-domain-unchecked", "advisor/request.py", "if t_lo < dT[0] - 1e-9 or t_hi > dT[1] + 1e-9:",
             "if t_lo < dT[0] - 1e-9:",
             tests=("tests/test_advisor.py::test_bad_requests", "tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse"),
             why="a T_max above the surrogate's domain is refused"),
    Mutation("fresh-ratio-below-one", "advisor/criterion.py", 'check_range("vibration_ratio", vibration_ratio, 1.0, 1000.0)',
             'check_range("vibration_ratio", vibration_ratio, 0.0, 1000.0)',
             tests=("tests/test_advisor.py::test_bad_requests", "tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse"),
             why="a ratio below 1 (quieter than a tight ring) is refused as HTTP refuses it"),
    Mutation("fresh-ratio-db-10log", "advisor/criterion.py", "({20 * np.log10(self.value):+.0f} dB",
             "({10 * np.log10(self.value):+.0f} dB",
             tests=("tests/test_rules.py::test_a_ratio_criterion_prints_its_decibels", "tests/test_advisor.py::test_raising_the_ratio_never_narrows_the_window",
                    "tests/test_advisor.py::test_infeasible_answer_looks_different_and_agrees_with_sensitivity"),
             why="a velocity ratio of 10 is +20 dB in the sentence"),
    Mutation("fresh-iso20816-g2r-ab", "advisor/limits.json", json_edit=(("classes", "group2-rigid", "A/B"), 1.8),
             tests=(T_HAND + "::test_every_iso_20816_3_class_and_zone_boundary_by_hand",),
             why="ISO 20816-3 group 2 rigid A/B = 1.4 mm/s"),
    Mutation("fresh-iso492-kea-p6", "advisor/iso492.json",
             json_edit=(("ranges_mm", 1, "outer_ring_radial_runout_Kea", "P6"), 10),
             tests=(T_HAND + "::test_every_iso_492_class_and_range_by_hand",), why="ISO 492 K_ea of P6 over 50–80 mm = 13 µm"),
    Mutation("fresh-iso286-h6-65to80", "advisor/iso286.json", json_edit=(("ranges_mm", 1, "shafts", "h6"), [-18, 0]),
             tests=(T_HAND + "::test_every_shipped_hole_class_against_iso_286_by_hand",
                    "tests/test_advisor.py::test_ring_deviations_against_the_standard"), why="h6 = IT6 = 19 µm over 65–80"),
    Mutation("fresh-verify-best-not-worst", "advisor/verify.py", "np.unravel_index(int(np.argmax(sub))",
             "np.unravel_index(int(np.argmin(sub))",
             tests=("tests/test_rules.py::test_verify_reruns_the_point_of_the_largest_upper_bound",),
             why="--verify reruns the largest upper bound in the window"),
    Mutation("fresh-admission-one-extra", "advisor/service/limits.py", "if self.admitted >= self.limit:",
             "if self.admitted > self.limit:",
             tests=("tests/test_rules.py::test_the_advice_queue_admits_exactly_its_number",
                    "tests/test_service.py::test_advise_queue_is_bounded_and_health_stays_fast"),
             why="ADVISE_CONCURRENCY + ADVISE_QUEUE admitted, not one more"),
    Mutation("fresh-batch-limit-off-by-one", "advisor/service/routes/predict.py", "if len(body.points) > MAX_BATCH:",
             "if len(body.points) >= MAX_BATCH:", tests=("tests/test_rules.py::test_a_batch_of_exactly_max_batch_points_is_answered", "tests/test_service.py::test_oversized_batch_and_body_413",),
             why="a batch of exactly MAX_BATCH points is answered"),
    Mutation("fresh-batch-confidence-ignored", "advisor/service/routes/predict.py",
             "**model._predict_arrays(q, body.confidence)}", "**model._predict_arrays(q, 0.95)}",
             tests=("tests/test_rules.py::test_a_batch_honours_its_confidence", "tests/test_service.py::test_predict_point_and_batch"),
             why="a batch's intervals at its own confidence"),
    Mutation("fresh-strict-bool-pinned", "advisor/service/schemas.py", "outer_ring_pinned: StrictBool = False",
             "outer_ring_pinned: bool = False",
             tests=("tests/test_rules.py::test_a_batch_of_exactly_max_batch_points_is_answered", "tests/test_service.py::test_numbers_are_strict", "tests/test_service.py::test_advise_bad_input_422_with_the_error_body"),
             why='"yes" or 1 is not true'),
    Mutation("fresh-ood-lower-kept", "surrogate/model.py",
             '            out["lower_mm_s"] = np.where(out["in_domain"], out["lower_mm_s"], np.nan)\n', "",
             tests=("tests/test_doors.py::test_inside_the_limits_outside_the_domain_is_answered_without_an_interval",
                    "tests/test_doors.py::test_predict_echoes_the_machine_of_every_row_and_no_interval_outside",
                    "tests/test_surrogate.py::test_out_of_domain_flagged"),
             why="an out-of-domain row has no interval at either end"),
    Mutation("fresh-ood-mixed-batch", "surrogate/model.py", 'if outside == "nan" and not out["in_domain"].all():',
             'if outside == "nan" and not out["in_domain"].any():',
             tests=("tests/test_doors.py::test_inside_the_limits_outside_the_domain_is_answered_without_an_interval",
                    "tests/test_doors.py::test_predict_echoes_the_machine_of_every_row_and_no_interval_outside",
                    "tests/test_surrogate.py::test_out_of_domain_flagged"),
             why="a batch with some rows inside still answers the others with NaN"),
    Mutation("fresh-card-any-schema-version", "surrogate/persist.py",
             'if card.get("schema_version") != MODEL_SCHEMA_VERSION:', 'if not isinstance(card.get("schema_version"), int):',
             tests=("tests/test_rules.py::test_a_card_of_another_schema_version_is_refused",
                    "tests/test_surrogate.py::test_tampered_or_pickled_model_refused"),
             why="a card of another schema version is refused"),
    Mutation("fresh-card-stray-file", "surrogate/persist.py",
             "present = {p.name for p in d.iterdir() if p.name != CARD}",
             'present = {p.name for p in d.iterdir() if p.suffix == ".safetensors"}',
             tests=("tests/test_surrogate.py::test_tampered_or_pickled_model_refused",
                    "tests/test_hardening.py::test_any_edit_of_a_model_directory_is_refused"),
             why="any file the card does not list is refused, not only weights"),
    Mutation("fresh-report-signature-unchecked", "highfi/io.py",
             "return hashlib.sha256(body).hexdigest() == m.group(1).decode()", "return True",
             tests=("tests/test_cli.py::test_named_outputs_replace_only_what_fitadvisor_wrote",
                    "tests/test_advisor.py::test_report_path_policy"),
             why="a signed report edited since is the user's"),
    Mutation("fresh-resume-any-input-matches", "surrogate/campaign/store.py",
             "(np.isnan(a) & np.isnan(b))).all(axis=1)", "(np.isnan(a) & np.isnan(b))).any(axis=1)",
             tests=("tests/test_campaign.py::test_a_stored_row_that_is_not_the_design_point_is_refused",
                    "tests/test_campaign.py::test_resume_with_every_value_nudged_one_ulp_makes_no_run"),
             why="a stored row matches only if every input agrees"),
    Mutation("fresh-run-id-no-campaign", "surrogate/campaign/store.py",
             'hashlib.sha256(f"{campaign}:{int(design_index)}".encode())', 'hashlib.sha256(f"{int(design_index)}".encode())',
             tests=("tests/test_rules.py::test_two_campaigns_never_share_a_run_id", "tests/test_campaign.py::test_campaign_writes_resumes_and_records_metadata",
                    "tests/test_campaign.py::test_shipped_dataset_holds_no_two_rows_of_one_design_point"),
             why="a run id names its campaign: two campaigns' runs never share one"),
    Mutation("fresh-build-reuses-stale-first", "advisor/build.py",
             'if getattr(model, "train_hash_", None) != dataset_hash(successful(read_dataset(data_path)[0])):',
             'if getattr(model, "train_hash_", None) is None:',
             tests=("tests/test_build.py::test_a_rebuild_after_a_kill_resumes_its_refinement",),
             why="the first model is reused only if fitted on this start design"),
    Mutation("fresh-radial-play-factor", "advisor/cli.py", '{"max_fit_clearance_mm": 2e-3 * max_radial_play_um}',
             '{"max_fit_clearance_mm": 1e-3 * max_radial_play_um}',
             tests=("tests/test_rules.py::test_the_max_radial_play_flag_is_a_diametral_clearance", "tests/test_machine.py::test_fretting_and_location_are_judged_with_their_sources",
                    "tests/test_advisor.py::test_radial_location_and_the_condition_of_rotation_by_hand"),
             why="radial play δ/2 in µm → diametral clearance in mm"),
    Mutation("fresh-vary-equal-bounds", "advisor/sensitivity.py", "np.isfinite(hi) and lo < hi)",
             "np.isfinite(hi) and lo <= hi)",
             tests=("tests/test_rules.py::test_the_edges_of_the_advices_inputs", "tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse",
                    "tests/test_machine.py::test_robust_window_holds_for_every_variant"),
             why="--vary NAME=X:X is no range"),
    Mutation("fresh-batch-low-limit-dropped", "surrogate/features.py",
             "ok = (v >= r.low if r.low_inclusive else v > r.low) & (v <= r.high)", "ok = v <= r.high",
             tests=("tests/test_doors.py::test_a_batch_row_outside_the_hard_limits_refuses_the_batch",
                    "tests/test_doors.py::test_the_python_frame_refuses_what_the_batch_refuses"),
             why="a batch row below a hard limit (0 rpm, 10 K) is refused"),
    Mutation("fresh-machine-upper-bound-dropped", "surrogate/model.py", "if not lo <= given[k] <= hi:",
             "if not lo <= given[k]:",
             tests=("tests/test_machine.py::test_for_machine_refuses_what_it_cannot_answer",
                    "tests/test_machine.py::test_query_cli_takes_the_machine_flags",
                    "tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse"),
             why="a machine input above the surrogate's domain is refused"),
    Mutation("fresh-given-grade-called-default", "advisor/machine.py",
             "return tuple(k for k in DESIGN_MACHINE if k in read and k not in set(given))",
             "return tuple(k for k in DESIGN_MACHINE if k in read)",
             tests=("tests/test_machine.py::test_a_config_keeps_the_design_machine_for_what_it_omits",
                    "tests/test_machine.py::test_advise_for_a_precision_spindle"),
             why="a grade the user gave is not called the default"),
    # Second fresh set, issue #35.9: written without reading the tests
    Mutation("fresh2-glance-failed-ignored", "advisor/glance.py", "        if self.failed:\n            return FAIL\n", "",
             tests=("tests/test_glance.py::test_an_infeasible_answer_fails_its_row_and_says_what_would_make_it",),
             why="no window meets the vibration limit: the row reads NOT JUDGED instead of FAIL"),
    Mutation("fresh2-glance-pt-margin-sign", "advisor/glance.py", "else (self.value - self.limit)",
             "else (self.limit - self.value)", tests=("tests/test_glance.py::test_the_check_rows_of_a_made_up_answer", "tests/test_glance.py::test_the_table_and_the_json_carry_one_value_per_quantity", "tests/test_glance.py::test_the_default_answer_is_a_headline_and_a_table_on_25_lines"),
             why="a separation margin's headroom (pt) with its sign flipped"),
    Mutation("fresh2-glance-creep-always-judged", "advisor/glance.py",
             'bore["load_rotates_above_rpm"] if bore.get("creep_judged") else None', 'bore["load_rotates_above_rpm"]',
             tests=("tests/test_glance.py::test_the_check_rows_of_a_made_up_answer", "tests/test_glance.py::test_the_table_and_the_json_carry_one_value_per_quantity", "tests/test_advisor.py::test_the_condition_of_rotation_is_a_constraint_unless_the_ring_is_pinned"),
             why="a pinned ring's creep row is judged PASS/FAIL instead of NOT JUDGED"),
    Mutation("fresh2-glance-none-on-any-row", "advisor/glance.py",
             'if key == "impacts_per_s" and q.get("upper") is not None', 'if q.get("upper") is not None',
             tests=("tests/test_glance.py::test_the_check_rows_of_a_made_up_answer", "tests/test_glance.py::test_a_count_that_saw_nothing_says_so", "tests/test_glance.py::test_the_table_and_the_json_carry_one_value_per_quantity"),
             why="any bore quantity below the impact resolution reads 'none (< … /s)'"),
    Mutation("fresh2-text-strips-integer-zeros", "highfi/jsonsafe.py",
             's = s.rstrip("0").rstrip(".") if "." in s else s', 's = s.rstrip("0").rstrip(".")',
             tests=("tests/test_glance.py::test_text_rounds_as_the_json_does",),
             why="a 0-decimal number loses its trailing zeros: 10000 rpm reads 1"),
    Mutation("fresh2-campbell-cache-ignores-machine", "advisor/service/routes/page.py",
             "machine = tuple(sorted(body.machine_values().items()))", "machine = ()",
             tests=("tests/test_rules.py::test_the_page_routes_answer_for_their_machine_and_give_back_their_place", "tests/test_whatif_browser.py::test_campbell_and_report_routes", "tests/test_rules.py::test_another_machine_gets_its_own_critical_speeds"),
             why="the Campbell diagram is the design machine's whatever machine the body gives"),
    Mutation("fresh2-report-admission-leak", "advisor/service/routes/page.py", "        s.admission.release()",
             "        pass", tests=("tests/test_rules.py::test_the_page_routes_answer_for_their_machine_and_give_back_their_place", "tests/test_whatif_browser.py::test_campbell_and_report_routes", "tests/test_rules.py::test_the_advice_queue_admits_exactly_its_number"),
             why="/report never releases its admission: after the queue fills, every one is a 429"),
    Mutation("fresh2-body-timeout-first-chunk-only", "advisor/service/limits.py",
             'complete = not message.get("more_body", False)', "complete = True",
             tests=("tests/test_doors.py::test_a_half_sent_body_gets_a_408_and_its_connection_back",),
             why="a body that stalls after its first piece is never a 408"),
    Mutation("fresh2-field-named-last", "advisor/service/schemas.py",
             'next((w for w in words if w in names), "body")', 'next((w for w in reversed(words) if w in names), "body")',
             tests=("tests/test_rules.py::test_a_refusal_names_the_first_field_it_mentions", "tests/test_doors.py::test_a_refused_machine_field_names_its_field", "tests/test_service.py::test_predict_bad_input_422_names_field"),
             why="a refusal names the last field it mentions, not the first"),
    Mutation("fresh2-bool-dtype-read-as-number", "surrogate/features.py",
             "if pd.api.types.is_bool_dtype(col.dtype) or (", "if False or (",
             tests=("tests/test_doors.py::test_a_batch_row_outside_the_hard_limits_refuses_the_batch", "tests/test_doors.py::test_the_python_frame_refuses_what_the_batch_refuses", "tests/test_surrogate.py::test_bad_queries_rejected"),
             why="a true/false column (bool dtype) is read as 1/0"),
    Mutation("fresh2-optional-columns-dropped", "surrogate/features.py",
             "names = list(columns) + [c for c in optional if c in df and c not in columns]",
             "names = list(columns)", tests=("tests/test_surrogate.py::test_varied_optional_input_becomes_a_feature", "tests/test_doors.py::test_the_python_frame_refuses_what_the_batch_refuses"),
             why="the machine columns are neither checked nor returned: a varied machine ignored"),
    Mutation("fresh2-fixed-columns-unchecked", "surrogate/model.py", "        self._check_fixed_columns(inputs)\n", "",
             tests=("tests/test_doors.py::test_a_fixed_machine_column_is_refused_as_the_flag_is",),
             why="a machine column a model does not read is silently ignored instead of refused"),
    Mutation("fresh2-median-not-clipped", "surrogate/model.py",
             'out["vibration_mm_s"] = np.clip(out["vibration_mm_s"], 0.0, None)', 'pass',
             tests=("tests/test_surrogate.py::test_interval_is_ordered", "tests/test_doors.py::test_inside_the_limits_outside_the_domain_is_answered_without_an_interval"),
             why="the median RMS may come out negative (latent floor −0.01)"),
    Mutation("fresh2-match-rtol-zero", "surrogate/campaign/store.py", "MATCH_RTOL = 1e-9", "MATCH_RTOL = 0.0",
             tests=("tests/test_campaign.py::test_resume_with_every_value_nudged_one_ulp_makes_no_run",),
             why="a 1-ulp difference in a design value reruns the point on resume"),
    Mutation("fresh2-writable-probe-no-ancestor", "highfi/io.py",
             'tempfile.mkstemp(prefix=".fitadvisor-probe-", dir=probe_in)',
             'tempfile.mkstemp(prefix=".fitadvisor-probe-", dir=d)',
             tests=("tests/test_rules.py::test_a_new_output_folder_is_writable_before_it_exists", "tests/test_doors.py::test_a_folder_that_cannot_be_written_is_refused_before_the_work", "tests/test_hardening.py::test_output_path_policy"),
             why="an --out folder that does not exist yet is refused as not writable"),
    Mutation("fresh2-model-out-files-unchecked", "surrogate/persist.py",
             "(out / n).is_file() and sha256_file(out / n) != digest", "False",
             tests=("tests/test_rules.py::test_a_changed_model_directory_is_refused_as_train_out", "tests/test_hardening.py::test_any_edit_of_a_model_directory_is_refused"),
             why="a model folder whose listed files were edited is replaced (only the card is checked)"),
    Mutation("fresh2-bore-read-as-ring", "advisor/fits.py",
             "h_lo, h_hi = iso286_deviations_um(bore_class, diameter_mm)",
             "h_lo, h_hi = ring_deviations_um(bore_class, diameter_mm)",
             tests=("tests/test_advisor.py::test_a_bore_p6_is_the_iso_286_hole_not_the_bearing_class", "tests/test_advisor.py::test_iso_fit_band_and_bad_classes"),
             why="issue #38 again: a bore P6 is read from ISO 492 (0/−11 µm) in the clearance band"),
    Mutation("fresh2-sentence-cold-is-assembly", "advisor/sentence.py",
             '(out.get("clearance_band_mm") or {}).get("T_min")', '(out.get("clearance_band_mm") or {}).get("assembly")',
             tests=("tests/test_glance.py::test_the_clearance_is_said_at_the_ranges_own_coldest_temperature",),
             why="the clearance 'at the range's coldest' is the assembly band"),
    Mutation("fresh2-vary-one-bound-checked", "advisor/sensitivity.py", "if not (lo <= v.low and v.high <= hi):",
             "if not (lo <= v.low or v.high <= hi):", tests=("tests/test_doors.py::test_advise_refuses_what_http_and_the_flags_refuse", "tests/test_machine.py::test_robust_window_holds_for_every_variant"),
             why="a --vary range past one end of the domain is accepted (clipped)"),
    Mutation("fresh2-worst-one-band-end", "advisor/verify.py",
             "np.abs(prob.sample_clearances - c))) for c in (c_lo, c_hi)]",
             "np.abs(prob.sample_clearances - c))) for c in (c_lo,)]",
             tests=("tests/test_rules.py::test_verify_reruns_the_point_of_the_largest_upper_bound",),
             why="the worst point is searched at the band's low clearance only"),
]


def _copy_tree(dst: Path) -> None:
    files = subprocess.run(["git", "ls-files", "-z"], cwd=ROOT, capture_output=True, check=True).stdout.split(b"\0")
    for f in filter(None, files):
        src = ROOT / f.decode()
        if src.is_file():
            (dst / f.decode()).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dst / f.decode())
    for f in ("tests/test_by_hand.py", "tests/test_trust.py", "tests/test_rules.py",
              "benchmarks/mutations.py"):   # untracked while new
        if (ROOT / f).is_file() and not (dst / f).exists():
            shutil.copy2(ROOT / f, dst / f)


def _apply(tree: Path, m: Mutation) -> str:
    path = tree / m.file
    original = path.read_text(encoding="utf-8")
    if m.json_edit:
        keys, value = m.json_edit
        data = json.loads(original)
        node = data
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
        path.write_text(json.dumps(data, indent=1), encoding="utf-8")
    else:
        n = original.count(m.old)
        if n != 1:
            raise SystemExit(f"mutation {m.id}: the text to replace occurs {n} times in {m.file}")
        path.write_text(original.replace(m.old, m.new), encoding="utf-8")
    return original


def run(only: str = "", timeout_s: float = 600.0) -> list[dict]:
    rows = []
    with tempfile.TemporaryDirectory(prefix="fitadvisor-mutants-") as tmp:
        tree = Path(tmp)
        _copy_tree(tree)
        for m in MUTATIONS:
            if only and not m.id.startswith(only):
                continue
            original = _apply(tree, m)
            t0 = time.perf_counter()
            try:
                # the copy comes first on sys.path (python -m pytest from its root), so the
                # mutated modules are the ones imported
                proc = subprocess.run([sys.executable, "-m", "pytest", "-x", "-q", "-p", "no:cacheprovider",
                                       *m.tests], cwd=tree, capture_output=True, text=True, timeout=timeout_s)
                killed = proc.returncode != 0
                last = (proc.stdout.strip().splitlines() or [""])[-1]
            except subprocess.TimeoutExpired:
                killed, last = True, f"timeout after {timeout_s:g} s"
            finally:
                (tree / m.file).write_text(original, encoding="utf-8")
            rows.append({"id": m.id, "file": m.file, "killed": killed, "seconds": round(time.perf_counter() - t0, 1),
                         "tests": " ".join(m.tests), "result": last[:100]})
            print(f"{'KILLED ' if killed else 'SURVIVED'}  {m.id:<28} {rows[-1]['seconds']:>6} s  {last[:70]}",
                  flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="run the mutations whose id starts with this")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "mutations.md"), help="Markdown table of the results")
    args = ap.parse_args()
    rows = run(args.only)
    killed = sum(r["killed"] for r in rows)
    lines = ["# Mutation testing (benchmarks/mutations.py)", "",
             f"{killed} of {len(rows)} mutants killed ({100 * killed / max(len(rows), 1):.0f} %), "
             f"command `python benchmarks/mutations.py{' --only ' + args.only if args.only else ''}`.", "",
             "| mutation | file | result | s | tests |", "|---|---|---|---|---|"]
    lines += [f"| {r['id']} | `{r['file']}` | {'killed' if r['killed'] else '**survived**'} | {r['seconds']} | "
              f"`{r['tests']}` |" for r in rows]
    Path(args.out).write_text("\n".join(lines) + "\n", encoding="utf-8")
    print(f"\n{killed} of {len(rows)} killed; table in {args.out}")


if __name__ == "__main__":
    main()
