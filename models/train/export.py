"""ONNX export (torch.export-based exporter, opset 20, fixed shapes, weights inline).

Each model is exported for one window or one image per call (batch 1), the way the FMU
runs it, with the weights inside the file (`external_data=False`) so tract loads it from
bytes. Beside each model, a few inputs and PyTorch's outputs in signal units are stored
under models/tensors/ for the Rust parity test.
"""

import warnings

import numpy as np
import onnx
import torch

from .common import ONNX_DIR, OPSET, TENSOR_DIR, sha256


def export(model: torch.nn.Module, example: torch.Tensor, name: str, input_name: str, output_name: str,
           directory=ONNX_DIR):
    directory.mkdir(parents=True, exist_ok=True)
    path = directory / f"{name}.onnx"
    model = model.cpu().eval()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        torch.onnx.export(model, (example.cpu(),), str(path), input_names=[input_name],
                          output_names=[output_name], opset_version=OPSET, dynamo=True,
                          external_data=False, verbose=False)
    proto = onnx.load(str(path))
    onnx.checker.check_model(proto)
    shape = lambda v: [d.dim_value for d in v.type.tensor_type.shape.dim]
    return {
        "file": f"onnx/{path.name}",
        "sha256": sha256(path),
        "bytes": path.stat().st_size,
        "opset": OPSET,
        "exporter": f"torch.onnx.export(dynamo=True) torch {torch.__version__.split('+')[0]}",
        "input": {"name": input_name, "shape": shape(proto.graph.input[0])},
        "output": {"name": output_name, "shape": shape(proto.graph.output[0])},
        "ops": sorted({n.op_type for n in proto.graph.node}),
    }


def store_tensors(name: str, inputs: np.ndarray, outputs: np.ndarray, directory=TENSOR_DIR) -> dict:
    directory.mkdir(parents=True, exist_ok=True)
    files = {}
    for kind, value in (("input", inputs), ("output", outputs)):
        path = directory / f"{name}_{kind}.npy"
        np.save(path, np.ascontiguousarray(value))
        files[kind] = f"tensors/{path.name}"
    return files


@torch.no_grad()
def check_padded_gru(trained, padded, x: np.ndarray) -> float:
    """Largest |difference| between the trained GRU and its padded export form."""
    trained.cpu().eval()
    padded.cpu().eval()
    xt = torch.as_tensor(x)
    return float((trained(xt) - padded(xt)).abs().max())
