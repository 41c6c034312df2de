"""Step `sweep-times --zeta 128 227`: tract inference time of the classifier at sizes not
trained here (the time depends on the shapes, not the weights), from untrained exports
kept out of the repository under out/models/sweep/. Section `sweep_times` of results.json.
"""

import argparse
import os
import subprocess

import torch

from .classifier import ComplexityClassifier, WithSoftmax
from .common import REPO, SEED, WORK, load_json, seed_everything, update_results
from . import export as ex


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--zeta", type=int, nargs="+", default=[128, 227])
    parser.add_argument("--seconds", type=float, default=3.0)
    args = parser.parse_args(argv)
    root = WORK / "sweep"
    (root / "onnx").mkdir(parents=True, exist_ok=True)
    for z in args.zeta:
        seed_everything(SEED)
        model = WithSoftmax(ComplexityClassifier(z)).eval()
        path = root / "onnx" / f"classifier_zeta{z}.onnx"
        with torch.no_grad():
            torch.onnx.export(model, (torch.zeros(1, 8, z, z),), str(path), input_names=["image"],
                              output_names=["confidence"], opset_version=ex.OPSET, dynamo=True,
                              external_data=False)
    cmd = ["cargo", "run", "--release", "-q", "-p", "fdi-tools", "--bin", "measure-times", "--",
           "--models", str(root), "--seconds", str(args.seconds)]
    print("$", " ".join(cmd), flush=True)
    subprocess.run(cmd, cwd=REPO, check=True, env=os.environ.copy())
    measured = load_json(root / "times.json")["models"]
    update_results("sweep_times", {str(z): measured[f"classifier_zeta{z}"] for z in args.zeta})


if __name__ == "__main__":
    main()
