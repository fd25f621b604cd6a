"""The experimental grid (docs/methods.md §6): conditions (trainer x architecture), runs and
Table 1.

A condition is named ``<trainer>-<arch>``: ``cma-cpg-4``, ``cma-mlp-2-8``, ``ppo-mlp-0-0``. Per
reward the grid holds 35 conditions; a run is a (reward, condition, seed) triple.
"""

from __future__ import annotations

import numbers
from collections.abc import Iterable
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from cpgmlp.controllers import CPG, MLP, NEIGHBOURHOODS, architecture
from cpgmlp.simulation.rewards import REWARDS, check_reward
from cpgmlp.training import trainers
from cpgmlp.training.trainers.base import check_seed

if TYPE_CHECKING:
    import pandas

TRAINERS = trainers.TRAINERS
WIDTHS = (1, 2, 4, 8, 16, 32, 64, 128)
"""Hidden-layer widths of the grid's MLPs."""
CMA_EXCLUDED = frozenset({"mlp-1-128", "mlp-2-64", "mlp-2-128"})
"""MLP architectures the grid does not train with CMA-ES."""

_CONDITION_FORMS = "cma-cpg-<k>, cma-mlp-<d>-<w>, ppo-mlp-<d>-<w>, ppocpg-cpg-<k>"


def paper_label(arch: str) -> str:
    """The paper's label of an architecture: ``c4``, ``m0_0``, ``m1_8``, ``m2_16``."""
    return architecture(arch).label


@dataclass(frozen=True)
class Condition:
    """One trainer with one architecture, e.g. ``Condition("cma", "cpg-4")``; validated."""

    trainer: str
    arch: str

    def __post_init__(self) -> None:
        name = f"{self.trainer}-{self.arch}"
        if self.trainer not in TRAINERS:
            raise ValueError(
                f"unknown trainer {self.trainer!r} in condition {name!r}; "
                f"valid trainers: {', '.join(TRAINERS)}"
            )
        try:
            controller = architecture(self.arch)
        except ValueError as error:
            raise ValueError(f"condition {name!r}: {error}") from None
        trainer = trainers.get(self.trainer)
        if controller.kind not in trainer.kinds:
            raise ValueError(
                f"{trainer.label} trains {trainer.trains} only, so {name!r} is not a condition; "
                f"valid forms: {_CONDITION_FORMS}"
            )

    @property
    def name(self) -> str:
        """``<trainer>-<arch>``, e.g. ``cma-cpg-4``."""
        return f"{self.trainer}-{self.arch}"

    @property
    def controller(self) -> CPG | MLP:
        """The architecture's controller object."""
        return architecture(self.arch)

    @property
    def kind(self) -> str:
        """``cpg`` or ``mlp``."""
        return self.controller.kind

    @property
    def depth(self) -> int | None:
        """MLP depth (0 for the perceptron), None for a CPG."""
        return self.controller.depth

    @property
    def width(self) -> int | None:
        """MLP width (0 for the perceptron), None for a CPG."""
        return self.controller.width

    @property
    def neighbourhood(self) -> int | None:
        """CPG neighbourhood range k, None for an MLP."""
        return self.controller.neighbourhood

    @property
    def group(self) -> str:
        """``CMA/CPG``, ``CMA/MLP`` or ``PPO/MLP``."""
        return f"{trainers.get(self.trainer).label}/{self.kind.upper()}"

    @property
    def subgroup(self) -> str:
        """Colour sub-group: ``CC`` for CPGs, else trainer initial, ``M`` and depth (``PM2``)."""
        if self.kind == "cpg":
            return "CC"
        return f"{trainers.get(self.trainer).label[0]}M{self.depth}"

    @property
    def num_params(self) -> int:
        """Trained parameters: the genome length for CMA-ES, the SB3 policy's size for PPO."""
        return trainers.get(self.trainer).count_params(self.arch)

    @property
    def label(self) -> str:
        """The paper's architecture label (see :func:`paper_label`)."""
        return paper_label(self.arch)

    @property
    def beyond_paper(self) -> bool:
        """Whether the paper has no such condition: a trainer it did not use, or an
        architecture it did not train with full CMA-ES."""
        return self.trainer not in trainers.PAPER_TRAINERS or (
            self.trainer == "cma" and self.arch in CMA_EXCLUDED)


def parse_condition(name: str) -> Condition:
    """The condition named ``<trainer>-<arch>``, else a one-line ``ValueError`` naming it."""
    if not isinstance(name, str) or "-" not in name:
        raise ValueError(f"malformed condition {name!r}; valid forms: {_CONDITION_FORMS}")
    trainer, arch = name.split("-", 1)
    return Condition(trainer, arch)


def _mlp_archs() -> list[str]:
    return ["mlp-0-0", *(f"mlp-{depth}-{width}" for depth in (1, 2) for width in WIDTHS)]


GRID: tuple[Condition, ...] = (
    *(Condition("cma", f"cpg-{k}") for k in NEIGHBOURHOODS),
    *(Condition("cma", arch) for arch in _mlp_archs() if arch not in CMA_EXCLUDED),
    *(Condition("ppo", arch) for arch in _mlp_archs()),
)
"""The 35 conditions trained per reward: CMA/CPG (4), CMA/MLP (14), PPO/MLP (17)."""

LARGE_CMA: tuple[Condition, ...] = tuple(
    Condition(trainer, arch) for trainer in ("sepcma", "vkd") for arch in ("cpg-6", *_mlp_archs())
)
"""Beyond the paper: sep-CMA-ES and VkD-CMA-ES on all 17 MLPs (the three full CMA-ES leaves
out included) and on c6, where full CMA-ES runs too (docs/methods.md §5.5)."""


PPO_CPG: tuple[Condition, ...] = tuple(Condition("ppocpg", f"cpg-{k}") for k in NEIGHBOURHOODS)
"""Beyond the paper, not in :data:`GRID`: PPO/CPG c0, c2, c4, c6 (docs/methods.md §5.4)."""
BEYOND_PAPER: tuple[Condition, ...] = LARGE_CMA + PPO_CPG
"""Every condition beyond the paper's grid (config/extended.yaml adds them)."""


def check_seeds(seeds: Iterable[Any]) -> tuple[int, ...]:
    """``seeds`` as a tuple of distinct integers >= 1, else a ``ValueError`` naming the bad one."""
    if isinstance(seeds, numbers.Number | str):
        raise ValueError(f"seeds must be a collection of integers, not {seeds!r}")
    checked: list[int] = []
    for seed in seeds:
        check_seed(seed)
        if int(seed) in checked:
            raise ValueError(f"seed {seed} is repeated")
        checked.append(int(seed))
    return tuple(checked)


def cells(
    seeds: Iterable[int],
    *,
    rewards: Iterable[str] = REWARDS,
    conditions: Iterable[Condition | str] = GRID,
) -> list[tuple[str, Condition, int]]:
    """Every (reward, condition, seed), reward-major then condition then seed."""
    seeds = check_seeds(seeds)
    rewards = [check_reward(reward) for reward in rewards]
    conditions = [c if isinstance(c, Condition) else parse_condition(c) for c in conditions]
    return [(reward, c, seed) for reward in rewards for c in conditions for seed in seeds]


def conditions_json() -> list[dict[str, Any]]:
    """One JSON-ready dict per grid condition (for ``cpgmlp params --json``)."""
    return [
        {
            "name": c.name,
            "trainer": c.trainer,
            "arch": c.arch,
            "group": c.group,
            "subgroup": c.subgroup,
            "label": c.label,
            "params": c.num_params,
        }
        for c in GRID
    ]


# ----------------------------------------------------------------------------------------- Table 1


def beyond_column(trainer: str) -> str:
    """Table 1's column of a trainer beyond the paper."""
    return f"{trainer} (beyond the paper)"


def _table1_rows(beyond: bool = False) -> list[dict[str, Any]]:
    """Rows of Table 1: CPGs, then MLPs by depth and width; None where not applicable. With
    ``beyond``, a column per trainer beyond the paper (:data:`BEYOND_PAPER`)."""
    conditions = GRID + (BEYOND_PAPER if beyond else ())
    trained = {(c.trainer, c.arch): c.num_params for c in conditions}
    archs = dict.fromkeys(c.arch for c in conditions)
    extra = dict.fromkeys(c.trainer for c in BEYOND_PAPER) if beyond else {}
    rows = []
    for arch in sorted(archs, key=lambda name: architecture(name).sort_key):
        controller = architecture(arch)
        rows.append(
            {
                "name": controller.label,
                "family": controller.kind.upper(),
                "N": controller.neighbourhood,
                "d": controller.depth,
                "w": controller.width or None,  # None for a CPG and for the perceptron (0)
                "CMA-ES": trained.get(("cma", arch)),
                "PPO": trained.get(("ppo", arch)),
                **{beyond_column(name): trained.get((name, arch)) for name in extra},
            }
        )
    return rows


def table1(beyond: bool = False) -> pandas.DataFrame:
    """The paper's Table 1 computed from the implementations, one row per grid architecture.

    Columns: ``name`` (paper label), ``family`` (CPG/MLP), ``N`` (CPG neighbourhood), ``d``, ``w``
    (MLP depth and width, ``w`` missing for the perceptron), ``CMA-ES`` and ``PPO`` (parameters
    trained, missing where the grid does not train that architecture with that trainer); with
    ``beyond``, also the architectures and a column per trainer beyond the paper.
    """
    import pandas

    frame = pandas.DataFrame(_table1_rows(beyond))
    for column in frame.columns.drop(["name", "family"]):
        frame[column] = frame[column].astype("Int64")
    return frame


def format_table1() -> str:
    """Table 1 as plain text, laid out as the paper's two sub-tables."""
    rows = _table1_rows()
    cpg = [[r["name"], r["N"], r["CMA-ES"]] for r in rows if r["family"] == "CPG"]
    mlp = [
        [r["name"], r["d"], "N/A" if r["w"] is None else r["w"], r["CMA-ES"], r["PPO"]]
        for r in rows
        if r["family"] == "MLP"
    ]
    return "\n".join(
        [
            "Table 1a: CPG parameters",
            _text_table(["name", "N", "params"], cpg),
            "",
            "Table 1b: MLP parameters (PPO counts actor, critic and log-std)",
            _text_table(["name", "d", "w", "CMA-ES", "PPO"], mlp),
            "-: not trained with this trainer in the grid (docs/methods.md §6)",
        ]
    )


def _text_table(header: list[str], rows: list[list[Any]]) -> str:
    """Columns padded to width: the first left-aligned, the others right-aligned."""
    cells = [header, *[["-" if cell is None else str(cell) for cell in row] for row in rows]]
    widths = [max(len(row[i]) for row in cells) for i in range(len(header))]
    lines = [
        "  ".join(
            cell.ljust(width) if i == 0 else cell.rjust(width)
            for i, (cell, width) in enumerate(zip(row, widths, strict=True))
        )
        for row in cells
    ]
    return "\n".join(lines)
