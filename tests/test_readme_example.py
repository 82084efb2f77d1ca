"""The README's example of a user's own task and its unit test, run as written there."""

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parent.parent / "README.md"


def _example_blocks() -> list[str]:
    text = README.read_text()
    section = text[text.index("## Testing your own tasks and constraints"):text.index("## Solvers")]
    return re.findall(r"```python\n(.*?)```", section, flags=re.S)


@pytest.fixture(scope="module")
def example():
    blocks = _example_blocks()
    assert len(blocks) == 2, "the README's section has the task and its test"
    namespace: dict = {}
    exec(compile(blocks[0] + blocks[1], str(README), "exec"), namespace)
    return namespace


def test_the_readme_task_passes_its_readme_test(example, wbc_robot):
    example["test_base_height"](wbc_robot)


def test_the_readme_test_would_catch_a_wrong_drift(example, wbc_robot):
    class Driftless(example["BaseHeightTask"]):
        def write(self, state, rows):
            super().write(state, rows)
            rows.target[:] += state.frame(self.frame_id).drift[2:3]

    example["BaseHeightTask"], original = Driftless, example["BaseHeightTask"]
    try:
        with pytest.raises(AssertionError, match="base_height: drift"):
            example["test_base_height"](wbc_robot)
    finally:
        example["BaseHeightTask"] = original
