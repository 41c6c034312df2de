"""The five learned base forecasters of Stage II (paper §III.A, DESIGN §4.4).

Every network maps a standardised window (batch, k = 60, 1) to the standardised
one-step prediction (batch, 1); `data.standardise` and its inverse wrap them. Sizes are
reduced from the paper's so that each trains on two CPU cores in minutes; the layouts
(recurrent cell, convolutional front end, residual paths, depthwise-separable flows) are
the paper's.
"""

import torch
from torch import nn

HIDDEN = 64


def last_step(rnn: nn.Module, seq: torch.Tensor) -> torch.Tensor:
    out, _ = rnn(seq)  # fresh zero state for every window
    return out[:, -1, :]


class Gru(nn.Module):
    """(a) One GRU layer and a linear read-out (eqs 3.4-3.7)."""

    def __init__(self, hidden: int = HIDDEN):
        super().__init__()
        self.rnn = nn.GRU(1, hidden, batch_first=True)
        self.head = nn.Linear(hidden, 1)

    def forward(self, x):
        return self.head(last_step(self.rnn, x))


class PaddedGru(nn.Module):
    """The GRU as exported for tract: input padded to two features, zero weight column.

    tract 0.23 fails on a GRU with one input feature and hidden size <= 64 ("GruSeq: xw
    not contiguous"). The padded feature is always zero and its input weights are zero,
    so the output is the trained GRU's exactly (checked by `export.check_padded_gru`).
    """

    def __init__(self, trained: Gru):
        super().__init__()
        hidden = trained.rnn.hidden_size
        self.rnn = nn.GRU(2, hidden, batch_first=True)
        with torch.no_grad():
            for name, value in trained.rnn.named_parameters():
                target = getattr(self.rnn, name)
                if name.startswith("weight_ih"):
                    target.zero_()
                    target[:, :1] = value
                else:
                    target.copy_(value)
        self.head = trained.head

    def forward(self, x):
        x = torch.cat([x, torch.zeros_like(x)], dim=-1)
        return self.head(last_step(self.rnn, x))


class Lstm(nn.Module):
    """(b) One LSTM layer and a linear read-out (eqs 3.8-3.10)."""

    def __init__(self, hidden: int = HIDDEN):
        super().__init__()
        self.rnn = nn.LSTM(1, hidden, batch_first=True)
        self.head = nn.Linear(hidden, 1)

    def forward(self, x):
        return self.head(last_step(self.rnn, x))


def conv_bn_relu(cin, cout, kernel, stride=1):
    return nn.Sequential(
        nn.Conv1d(cin, cout, kernel, stride=stride, padding=kernel // 2, bias=False),
        nn.BatchNorm1d(cout),
        nn.ReLU(),
    )


class CnnLstm(nn.Module):
    """(c) Two convolutions, the raw input concatenated as a residual path, one LSTM.

    The residual path carries the short-term features that the convolutions smooth
    away straight into the LSTM (paper §III.A.3).
    """

    def __init__(self, channels: int = 16, hidden: int = HIDDEN):
        super().__init__()
        self.cnn = nn.Sequential(conv_bn_relu(1, channels, 5), conv_bn_relu(channels, channels, 3))
        self.rnn = nn.LSTM(channels + 1, hidden, batch_first=True)
        self.head = nn.Linear(hidden, 1)

    def forward(self, x):
        features = self.cnn(x.transpose(1, 2)).transpose(1, 2)
        return self.head(last_step(self.rnn, torch.cat([features, x], dim=-1)))


class Bottleneck(nn.Module):
    """ResNet's bottleneck: 1x1 reduce, 3 conv, 1x1 expand (x4), identity or projection."""

    expansion = 4

    def __init__(self, cin, mid, stride):
        super().__init__()
        cout = mid * self.expansion
        self.body = nn.Sequential(
            conv_bn_relu(cin, mid, 1),
            conv_bn_relu(mid, mid, 3, stride),
            nn.Conv1d(mid, cout, 1, bias=False),
            nn.BatchNorm1d(cout),
        )
        self.shortcut = (
            nn.Identity()
            if stride == 1 and cin == cout
            else nn.Sequential(nn.Conv1d(cin, cout, 1, stride=stride, bias=False), nn.BatchNorm1d(cout))
        )
        self.relu = nn.ReLU()

    def forward(self, x):
        return self.relu(self.body(x) + self.shortcut(x))


class ResNet50Lstm(nn.Module):
    """(d) 1-D ResNet-50 layout [3, 4, 6, 3] bottlenecks, then one LSTM.

    Width reduced 8x from ResNet-50's (stage widths 8/16/32/64 instead of 64/128/256/512,
    outputs 32..256 channels); depth and strides as ResNet-50 (1, 2, 2, 2), no stem pooling,
    so the 60-step window reaches the LSTM as 8 steps of 256 features.
    """

    layout = (3, 4, 6, 3)

    def __init__(self, width: int = 8, hidden: int = HIDDEN):
        super().__init__()
        layers = [conv_bn_relu(1, 2 * width, 7)]
        cin = 2 * width
        for stage, blocks in enumerate(self.layout):
            mid = width * 2**stage
            for block in range(blocks):
                stride = 2 if stage > 0 and block == 0 else 1
                layers.append(Bottleneck(cin, mid, stride))
                cin = mid * Bottleneck.expansion
        self.backbone = nn.Sequential(*layers)
        self.rnn = nn.LSTM(cin, hidden, batch_first=True)
        self.head = nn.Linear(hidden, 1)

    def forward(self, x):
        features = self.backbone(x.transpose(1, 2)).transpose(1, 2)
        return self.head(last_step(self.rnn, features))


class SeparableConv(nn.Module):
    """Depthwise convolution followed by a pointwise one (Xception's building block)."""

    def __init__(self, cin, cout, kernel=3):
        super().__init__()
        self.depthwise = nn.Conv1d(cin, cin, kernel, padding=kernel // 2, groups=cin, bias=False)
        self.pointwise = nn.Conv1d(cin, cout, 1, bias=False)

    def forward(self, x):
        return self.pointwise(self.depthwise(x))


class XceptionBlock(nn.Module):
    """ReLU-SepConv-BN-ReLU-SepConv-BN-MaxPool(stride 2) with a strided 1x1 projection."""

    def __init__(self, cin, cout, first_relu=True):
        super().__init__()
        self.body = nn.Sequential(
            nn.ReLU() if first_relu else nn.Identity(),
            SeparableConv(cin, cout),
            nn.BatchNorm1d(cout),
            nn.ReLU(),
            SeparableConv(cout, cout),
            nn.BatchNorm1d(cout),
            nn.MaxPool1d(3, stride=2, padding=1),
        )
        self.shortcut = nn.Sequential(nn.Conv1d(cin, cout, 1, stride=2, bias=False), nn.BatchNorm1d(cout))

    def forward(self, x):
        return self.body(x) + self.shortcut(x)


class XceptionLstm(nn.Module):
    """(e) Modified Xception: entry flow and exit flow, the middle flow removed; one LSTM.

    Entry: two plain convolutions (16, 32) and two separable residual blocks (64, 128);
    exit: one separable residual block (192) and a separable convolution (256). Widths
    are Xception's divided by 4 to 8; the 60-step window reaches the LSTM as 8 steps.
    """

    def __init__(self, hidden: int = HIDDEN):
        super().__init__()
        self.entry = nn.Sequential(
            conv_bn_relu(1, 16, 3),
            conv_bn_relu(16, 32, 3),
            XceptionBlock(32, 64, first_relu=False),
            XceptionBlock(64, 128),
        )
        self.exit = nn.Sequential(
            XceptionBlock(128, 192),
            SeparableConv(192, 256),
            nn.BatchNorm1d(256),
            nn.ReLU(),
        )
        self.rnn = nn.LSTM(256, hidden, batch_first=True)
        self.head = nn.Linear(hidden, 1)

    def forward(self, x):
        features = self.exit(self.entry(x.transpose(1, 2))).transpose(1, 2)
        return self.head(last_step(self.rnn, features))


# Name in the config -> (class, the paper's name). Order is the paper's (Table 3.1).
NETWORKS = {
    "gru": (Gru, "GRU"),
    "lstm": (Lstm, "LSTM"),
    "cnn_lstm": (CnnLstm, "CNN-LSTM"),
    "resnet50_lstm": (ResNet50Lstm, "ResNet-50-LSTM"),
    "xception_lstm": (XceptionLstm, "Modified Xception-LSTM"),
}


def parameter_count(model: nn.Module) -> int:
    return sum(p.numel() for p in model.parameters() if p.requires_grad)
