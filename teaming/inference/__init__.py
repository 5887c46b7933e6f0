"""The paper's mathematics, pure numpy/scipy: costs, prediction, hindsight optimisation."""
