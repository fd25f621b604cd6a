$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  A cpgmlp workflow config (config/paper.yaml, config/smoke.yaml, ...), validated by
  snakemake.utils.validate in rules/common.smk before any job starts, once resolved over its
  bases: a config file that says `extends: <file>` (relative to itself) holds only what differs
  from that file (cpgmlp.training.configs.load_config: mappings merge, lists and scalars replace, null
  removes a key). Every key is required of the resolved config; a config given with --configfile
  replaces the Snakefile's default (config/paper.yaml) whole. rules/common.smk then checks what a
  schema cannot: each condition with cpgmlp.training.conditions.parse_condition, and each budget against
  one generation (cma) or one rollout (ppo).
type: object
additionalProperties: false
required: [name, description, smoke, quirk_set, servo, rewards, conditions, seeds, budgets,
           data_root, report_root]
properties:
  name:
    description: short name of the config, shown in the report's title and provenance
    type: string
    pattern: "^[A-Za-z0-9_.-]+$"
  description:
    description: one sentence on what this config is for, shown in the report
    type: string
  smoke:
    description: true if the numbers are not results (the report says so in its title)
    type: boolean
  quirk_set:
    description: the quirk switches of docs/methods.md §8 on (paper) or off (corrected) (cpgmlp.simulation.quirks.QUIRK_SETS)
    enum: [paper, corrected]
  servo:
    description: >-
      servo setting of every run: a documented set (cpgmlp.robot.SERVO_SETS) or constants
      kp<kp>-kv<kv>-arm<armature> (cpgmlp.robot.SERVO_PATTERN); or a setting per group
      ("CMA/CPG": legacy, ...) naming every group of the conditions (cpgmlp.workflow.servo_of)
    oneOf:
      - $ref: "#/$defs/servo_set"
      - type: object
        minProperties: 1
        additionalProperties: {$ref: "#/$defs/servo_set"}
  rewards:
    description: rewards to train on (cpgmlp.simulation.rewards.REWARDS)
    type: array
    minItems: 1
    uniqueItems: true
    items:
      enum: [speed, gym, kernels]
  conditions:
    description: >
      conditions <trainer>-<arch> (cma-cpg-<k>, cma-mlp-<d>-<w>, ppo-mlp-<d>-<w>; beyond the paper
      sepcma-…, vkd-… and ppocpg-cpg-<k>): one list
      trained on every reward, or a mapping from reward to the list trained on it
    oneOf:
      - $ref: "#/$defs/condition_list"
      - type: object
        additionalProperties: false
        minProperties: 1
        properties:
          speed: {$ref: "#/$defs/condition_list"}
          gym: {$ref: "#/$defs/condition_list"}
          kernels: {$ref: "#/$defs/condition_list"}
  seeds:
    description: seeds, integers >= 1 (pycma treats 0 as time-based)
    type: array
    minItems: 1
    uniqueItems: true
    items:
      type: integer
      minimum: 1
  budgets:
    description: training budget per trainer
    type: object
    additionalProperties: false
    required: [cma, ppo]
    properties:
      cma:
        description: CMA-ES evaluations (paper 10000), at least one generation
        type: integer
        minimum: 1
      ppo:
        description: PPO timesteps (paper 2000000), at least one rollout (2048)
        type: integer
        minimum: 1
      sepcma:
        description: sep-CMA-ES evaluations (beyond the paper; 10000 as CMA-ES), needed by sepcma-* conditions
        type: integer
        minimum: 1
      vkd:
        description: VkD-CMA-ES evaluations (beyond the paper; 10000 as CMA-ES), needed by vkd-* conditions
        type: integer
        minimum: 1
      ppocpg:
        description: PPO/CPG timesteps (beyond the paper; 2000000 as PPO), needed by ppocpg-* conditions
        type: integer
        minimum: 1
  data_root:
    description: folder of runs/, aggregate/ and workflow/ (logs, benchmarks, executed notebooks)
    type: string
    minLength: 1
  report_root:
    description: folder of index.html, tables/ and figures/
    type: string
    minLength: 1
  train:
    description: >
      optional, default true; false: train nothing, report on the runs of the grid that are
      finished under data_root (the others are shown as not run), e.g. the committed results/
    type: boolean
  calibration_root:
    description: >
      optional: folder of the servo calibration runs (<calibration_root>/<servo>/runs/...),
      whose comparison with the paper the report then shows
    type: string
    minLength: 1
  fitted:
    description: >
      optional: the runs of the servo identification among this config's, fitted (they chose
      the robot), not fresh: a run of the identification's config (one with settings) on the
      run's servo setting at one of the given seeds is read from that setting's data_root, not
      from this config's (cpgmlp.workflow.with_fitted)
    type: object
    additionalProperties: false
    required: [config, seeds]
    properties:
      config:
        type: string
        minLength: 1
      seeds:
        type: array
        minItems: 1
        uniqueItems: true
        items:
          type: integer
          minimum: 1
  settings:
    description: >
      optional: servo settings (config/calibration.yaml's), each mapped to what differs for it
      (often nothing); the workflow then trains the runs of every setting, the config of setting
      <s> being this one with servo <s>, name <name>-<s>, data_root <data_root>/<s> and
      report_root <report_root>/<s>, merged with the setting's own keys
      (cpgmlp.training.configs.setting_configs), each validated by this schema
    type: object
    minProperties: 1
    propertyNames: {$ref: "#/$defs/servo_set"}
    additionalProperties:
      type: [object, "null"]
  other_settings:
    description: >
      optional: config files of the same study on other servo settings, training nothing
      (config/legacy.yaml, ...), whose finished runs the report sets beside this config's: the
      nine champion cells against the paper's and every claim's verdict on each setting
    type: array
    minItems: 1
    uniqueItems: true
    items:
      type: string
      minLength: 1
$defs:
  condition_list:
    type: array
    minItems: 1
    uniqueItems: true
    items:
      type: string
      # ARCH_PATTERN of cpgmlp.controllers, after the trainer (a test keeps them equal)
      pattern: "^(cma|ppo|sepcma|vkd|ppocpg)-(cpg-(0|[1-9][0-9]*)|mlp-(0|[1-9][0-9]*)-(0|[1-9][0-9]*))$"
  servo_set:
    # a documented set, cpgmlp.robot.SERVO_SETS, or constants, cpgmlp.robot.SERVO_PATTERN (a
    # test keeps them equal)
    oneOf:
      - enum: [legacy, optuna, early]
      - type: string
        pattern: "^kp(\\d+(?:\\.\\d+)?)-kv(\\d+(?:\\.\\d+)?)-arm(\\d+(?:\\.\\d+)?)$"
