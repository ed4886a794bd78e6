"""MathematicalProgram modules: plain functions, inputs -> frozen result dataclass."""
