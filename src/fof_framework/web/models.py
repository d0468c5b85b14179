"""Typed request and response bodies of the web editor's HTTP API (its OpenAPI schema)."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field

Value = str | int | float | bool | dict[str, Any] | None
"""A parameter value: prefixed name or IRI, literal, ``{from_step, output}``, or null."""


class Edit(BaseModel):
    """Every edit names the task revision the page last saw (conflict detection)."""

    revision: int | None = Field(
        None, description="The revision this edit is based on; another one is a conflict (409)."
    )


class AddStep(Edit):
    skill: str = Field(..., description="Skill of the new step, e.g. 'pick'.")
    params: dict[str, Value] = Field(default_factory=dict)
    at: int | None = Field(None, description="Insert at this index (default: append).")
    label: str | None = None


class SetParam(Edit):
    value: Value = Field(..., description="The new value; null removes an optional parameter.")


class MoveStep(Edit):
    to: int


class Relabel(Edit):
    skill: str = Field(..., description="The skill the step becomes (e.g. a ranked alternative).")


class StepLabel(Edit):
    label: str | None = None


class TaskMeta(Edit):
    label: str | None = None
    comment: str | None = None


class SaveAs(Edit):
    path: str = Field(..., description="File inside the workspace, .yaml/.yml or .ttl.")


class OpenTask(BaseModel):
    path: str = Field(..., description="Task file inside the workspace, .yaml/.yml or .ttl.")


class Record(BaseModel):
    kind: str = Field("touch", description="What the teaching simulator demonstrates.")
    seed: int = Field(0, ge=0, description="Seed of the simulated person.")


class Recognize(BaseModel):
    speed: float = Field(
        1.0, ge=0.0, le=100.0, description="Replay speed (1: real time; 0: as fast as possible)."
    )


class Accept(Edit):
    at: int | None = Field(None, description="Insert the steps here (default: append).")
    whole_task: bool | None = Field(
        None, description="Read as a skill sequence (default: when the grasp changes in it)."
    )
    skill: str | None = Field(
        None, description="Single-skill demonstration: this skill instead of the recognized one."
    )


class Problem(BaseModel):
    step: int | None
    skill: str
    parameter: str | None
    message: str


class ValidationState(BaseModel):
    ok: bool
    problems: list[Problem]
    warnings: list[str]
    shacl: str


class ParamValue(BaseModel):
    value: Value
    text: str


class RankedAlternative(BaseModel):
    skill: str
    score: float


class Origin(BaseModel):
    file: str
    index: int
    start: int
    end: int
    label: str
    edited: bool
    alternatives: list[RankedAlternative]


class Step(BaseModel):
    index: int
    skill: str
    label: str | None
    params: dict[str, ParamValue]
    origin: Origin | None


class TaskState(BaseModel):
    """The task as the page shows it."""

    revision: int
    name: str
    label: str | None
    comment: str | None
    workcell: str | None
    path: str
    steps: list[Step]
    validation: ValidationState
    history: list[str]
    can_undo: bool
    can_redo: bool


class AddedSteps(BaseModel):
    added: list[int]
    task: TaskState


class Options(BaseModel):
    """The values a parameter may take in the world before its step (thesis 8.1.2)."""

    step: int
    skill: str
    parameter: str
    label: str
    comment: str
    type: str
    unit: str | None
    required: bool
    default: Any
    current: Value
    resolved: str | None
    values: list[Any]
    labels: dict[str, str | None]
    references: list[dict[str, Any]]
    checked: bool
    exact: bool
    note: str


class ParameterInfo(BaseModel):
    name: str
    type: str
    label: str
    comment: str
    unit: str
    required: bool
    default: Any


class OutputInfo(BaseModel):
    name: str
    type: str
    label: str


class SkillInfo(BaseModel):
    name: str
    label: str
    comment: str
    kind: str
    parameters: list[ParameterInfo]
    outputs: list[OutputInfo]


class ErrorBody(BaseModel):
    """What a refused request says: the message and, for an edit, where."""

    detail: str
    reason: str | None = Field(None, description="The message without step and parameter.")
    step: int | None = None
    skill: str | None = None
    parameter: str | None = None


class DemoInfo(BaseModel):
    index: int
    name: str | None
    label: str | None
    samples: int
    duration: float
    whole_task: bool


class DemoFileInfo(BaseModel):
    id: int
    file: str
    skipped: list[str]
    demonstrations: list[DemoInfo]


class RunStep(BaseModel):
    index: int
    skill: str
    label: str | None
    state: str
    reason: str | None
    outputs: dict[str, str]
    duration: float | None


class RunState(BaseModel):
    status: str
    run: int
    task_file: str | None = None
    message: str | None = None
    steps: list[RunStep]
    report: dict[str, Any] | None = None
