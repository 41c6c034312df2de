"""The complexity classifier CNN of Stage I (paper Table 4.1, eqs 33-34, DESIGN §4.3).

Three blocks conv 3x3 -> batch norm -> ReLU -> spatial attention, the first two followed
by 2x2 max pooling (Table 4.1: 227 -> 113 -> 56, no pooling after the third), flatten,
one fully connected layer to r = 3 classes. The exported graph ends in a softmax, so its
output is the normalised confidence C_n of eq 33.
"""

import torch
from torch import nn

CHANNELS = (64, 64, 128)
ATTENTION_KERNEL = 7


class SpatialAttention(nn.Module):
    """Channel mean and max -> conv -> sigmoid -> multiply (CBAM's spatial branch)."""

    def __init__(self, kernel: int = ATTENTION_KERNEL):
        super().__init__()
        self.conv = nn.Conv2d(2, 1, kernel, padding=kernel // 2)

    def forward(self, x):
        pooled = torch.cat([x.mean(dim=1, keepdim=True), x.amax(dim=1, keepdim=True)], dim=1)
        return x * torch.sigmoid(self.conv(pooled))


def block(cin: int, cout: int, pool: bool) -> nn.Sequential:
    layers = [nn.Conv2d(cin, cout, 3, padding=1), nn.BatchNorm2d(cout), nn.ReLU(), SpatialAttention()]
    if pool:
        layers.append(nn.MaxPool2d(2))
    return nn.Sequential(*layers)


def feature_size(zeta: int) -> int:
    return (zeta // 2) // 2


class ComplexityClassifier(nn.Module):
    def __init__(self, zeta: int, in_channels: int = 8, classes: int = 3):
        super().__init__()
        a, b, c = CHANNELS
        self.features = nn.Sequential(block(in_channels, a, True), block(a, b, True), block(b, c, False))
        self.fc = nn.Linear(c * feature_size(zeta) ** 2, classes)

    def forward(self, x):
        """Logits; training uses cross entropy on them."""
        return self.fc(self.features(x).flatten(1))


class WithSoftmax(nn.Module):
    """The exported form: confidences that sum to one (eq 33)."""

    def __init__(self, net: ComplexityClassifier):
        super().__init__()
        self.net = net

    def forward(self, x):
        return torch.softmax(self.net(x), dim=1)
