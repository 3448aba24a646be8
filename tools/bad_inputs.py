"""The catalogue of bad inputs and the exact one-line error each gets (docs/bad-input.md is generated from
it; tests/test_bad_input.py runs every case). ``{dir}`` stands for a scratch directory the test makes:
``{dir}/finished`` holds a finished run, ``{dir}/corrupt`` a run whose log is corrupted, ``{dir}/junk.mcap``
a file that is not MCAP, ``{dir}/cut.mcap`` a log cut after its first bytes."""

ES_KEYS = "es.beta1, es.beta2, es.epsilon, es.lr, es.name, es.normalizer_all, es.normalizer_fraction, es.normalizer_var_floor, es.pairs, es.rank_within, es.sigma, es.weight_decay"
TOP_KEYS = "auto_resume, budget_steps, checkpoint_every, device, env, es, experiment, max_generations, network, physics, quiet, replications, resume, resume_force, rollout, seed, strategy, together, wall_limit"

# (program, arguments, the error line after "<program>: error: ")
CASES: list[tuple[str, list[str], str]] = [
  ("warpevo-train", ["env=walker"], "unknown env 'walker'; valid choices: ant, hopper"),
  ("warpevo-train", ["network=lstm"], "unknown network 'lstm'; valid choices: gated, standard"),
  ("warpevo-train", ["strategy=third"], "unknown strategy 'third'; valid choices: paired, per_behaviour"),
  ("warpevo-train", ["-m", "strategy=paired,third"], "unknown strategy 'third'; valid choices: paired, per_behaviour"),
  ("warpevo-train", ["es=cma"], "unknown es 'cma'; valid choices: openai"),
  ("warpevo-train", ["experiment=paper"], "unknown experiment 'paper'; valid choices: large_population, paper_ant, paper_hopper, quickstart"),
  ("warpevo-train", ["es.sigma=0"], "es.sigma=0.0 must be > 0"),
  ("warpevo-train", ["es.sigma=-0.1"], "es.sigma=-0.1 must be > 0"),
  ("warpevo-train", ["es.lr=0"], "es.lr=0.0 must be > 0"),
  ("warpevo-train", ["budget_steps=0"], "budget_steps=0 must be > 0"),
  ("warpevo-train", ["budget_steps=-5"], "budget_steps=-5 must be > 0"),
  ("warpevo-train", ["replications=0"], "replications=0 must be > 0"),
  ("warpevo-train", ["max_generations=0"], "max_generations=0 must be > 0"),
  ("warpevo-train", ["wall_limit=0"], "wall_limit=0.0 must be > 0"),
  ("warpevo-train", ["rollout.streams=0"], "rollout.streams=0 must be > 0"),
  ("warpevo-train", ["es.beta1=1"], "es.beta1=1.0, es.beta2=0.999 must be in [0, 1)"),
  ("warpevo-train", ["es.normalizer_fraction=1.5"], "es.normalizer_fraction=1.5 must be in (0, 1]"),
  ("warpevo-train", ["es.pairs=abc"], "Error merging override es.pairs=abc: Value 'abc' of type 'str' could not be converted to Integer"),
  ("warpevo-train", ["seed=1.5"], "Error merging override seed=1.5: Value '1.5' of type 'float' could not be converted to Integer"),
  ("warpevo-train", ["quiet=maybe"], "Error merging override quiet=maybe: Value 'maybe' is not a valid bool (type str)"),
  ("warpevo-train", ["es.sigmaa=1"], f"unknown key 'es.sigmaa'; valid keys under es: {ES_KEYS}"),
  ("warpevo-train", ["lr=0.1"], f"unknown key 'lr'; valid keys: {TOP_KEYS}"),
  ("warpevo-train", ["network=gated", "network.split=half"], "unknown network.split 'half'; valid choices: paper, reference_code"),
  ("warpevo-train", ["es.rank_within=pair"], "unknown es.rank_within 'pair'; valid choices: all, behaviour"),
  ("warpevo-train", ["env.reward_variant=code"], "unknown env.reward_variant 'code'; valid choices: paper, reference_code"),
  ("warpevo-train", ["device=tpu"], "unknown device 'tpu'; valid choices: auto, cpu, cuda:N, per_job"),
  ("warpevo-train", ["hydra.run.dir=/proc/warpevo"], "hydra.run.dir='/proc/warpevo' cannot be created: /proc is not writable (No such file or directory)"),
  ("warpevo-train", ["resume=/nonexistent"], "resume='/nonexistent': no such directory"),
  ("warpevo-train", ["resume={dir}"], "resume='{dir}': no seed_*.mcap run logs there"),
  (
    "warpevo-train",
    ["resume={dir}/finished"],
    "resume='{dir}/finished': the run already finished (summary.json is there); raise max_generations or budget_steps to extend it",
  ),
  ("warpevo-train", ["resume={dir}/corrupt"], "resume='{dir}/corrupt': seed_1.mcap is not a readable warpevo log (not an MCAP file: bad magic bytes)"),
  ("warpevo-inspect", ["{dir}/missing.mcap"], "cannot read '{dir}/missing.mcap': No such file or directory"),
  ("warpevo-inspect", ["{dir}/junk.mcap"], "'{dir}/junk.mcap' is not a warpevo run log (not an MCAP file: bad magic bytes)"),
  ("warpevo-inspect", ["{dir}/cut.mcap"], "'{dir}/cut.mcap' is not a warpevo run log (the file ends inside a record: cut short)"),
  ("warpevo-inspect", ["{dir}/empty"], "'{dir}/empty' holds no readable seed_<seed>.mcap run logs"),
  ("warpevo-inspect", ["{dir}/corrupt"], "'{dir}/corrupt' holds no readable seed_<seed>.mcap run logs"),
  ("warpevo-inspect", ["{dir}/finished", "--csv", "-"], "--csv needs one seed_<seed>.mcap log, not the run dir '{dir}/finished'"),
  ("warpevo-inspect", ["{dir}/finished", "--window", "0"], "--window=0 must be >= 1"),
  ("warpevo-inspect", ["{dir}/finished", "--steps", "0"], "--steps=0 must be >= 1"),
  (
    "warpevo-inspect",
    ["{dir}/finished/seed_1.mcap", "--steps", "5"],
    "--steps needs a run dir, not the one log '{dir}/finished/seed_1.mcap' (its --csv has every generation's steps)",
  ),
  ("warpevo-report", ["{dir}/nowhere"], "no such file or directory: '{dir}/nowhere'"),
  ("warpevo-report", ["{dir}/empty"], "no warpevo run logs (seed_*.mcap) with a post-evaluation under '{dir}/empty'"),
  ("warpevo-report", ["{dir}/finished", "--window", "0"], "--window=0 must be >= 1"),
  ("warpevo-report", ["{dir}/finished", "--steps", "0"], "--steps=0 must be >= 1"),
  (
    "warpevo-report",
    ["{dir}/finished", "--steps", "100", "--best"],
    "--best replays the latest best policies, --steps compares at an earlier point: use one of them",
  ),
  ("warpevo-replay", ["{dir}/missing.mcap"], "no such file: '{dir}/missing.mcap'"),
  ("warpevo-replay", ["{dir}/junk.mcap"], "'{dir}/junk.mcap' is not a warpevo run log (not an MCAP file: bad magic bytes)"),
  ("warpevo-carry", ["stub", "{dir}/nowhere", "{dir}/stub"], "stub='{dir}/nowhere': no such directory"),
  ("warpevo-carry", ["stub", "{dir}/finished", "{dir}/finished"], "stub: '{dir}/finished' exists and is not an empty directory"),
  ("warpevo-carry", ["merge", "{dir}/empty", "{dir}/finished"], "merge='{dir}/empty': no seed_*.mcap run logs there"),
  (
    "warpevo-carry",
    ["merge", "{dir}/corrupt", "{dir}/finished"],
    "merge='{dir}/corrupt': seed_1.mcap is not a readable warpevo log (not an MCAP file: bad magic bytes)",
  ),
  ("warpevo-carry", ["save", "{dir}/empty", "{dir}/state"], "save='{dir}/empty': no seed_*.mcap run logs there"),
  (
    "warpevo-carry",
    ["restore", "{dir}/finished", "{dir}/restored"],
    "restore: '{dir}/finished' holds no saved state (stub/ and history/, as warpevo-carry save writes them)",
  ),
]
