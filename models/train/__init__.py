"""Training of the learned models of the FDI mitigation pipeline (DESIGN §4.3-4.4).

Stage I's complexity classifier CNN (paper Table 4.1) and the five base forecasters of
Stage II (paper §III.A), trained in PyTorch on the Stage I benchmark generator's data,
exported to ONNX for tract, then assigned to complexity levels (eq 3.12) with inference
times measured in the Rust runtime. `python -m models.train all` runs every step.
"""
