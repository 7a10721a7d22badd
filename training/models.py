"""PyTorch models: the study's LSTM and its feedforward ANN.

LSTM, our reading of the study's "eight layers" (Matlab Deep Learning Toolbox names):
1 sequenceInputLayer → 2 fullyConnectedLayer(200) → 3 reluLayer → 4 lstmLayer(200) →
5 fullyConnectedLayer(head_units) → 6 reluLayer → 7 fullyConnectedLayer(H) →
8 regressionLayer (half-MSE). Dropout (between 4 and 5) is active in training only and has
no weights, so the numpy core (fmus/predictor/predictor_core.py) needs none of it.

ANN: the study's feedforward network with 5 hidden layers × 200 (ReLU). Its input is the
flattened short history of ``ann_history`` frames (the current frame and the ones before),
so it sees the same information the LSTM can accumulate over that span.
"""
from __future__ import annotations

import numpy as np
import torch
from torch import nn


class LstmModel(nn.Module):
    """Sequence-to-sequence: (N, T, F) normalised features → (N, T, H) normalised targets."""

    architecture = "lstm"

    def __init__(self, n_features: int, n_outputs: int, fc_units: int = 200, hidden: int = 200,
                 lstm_layers: int = 1, head_units: int = 100, dropout: float = 0.1):
        super().__init__()
        self.args = {"n_features": n_features, "n_outputs": n_outputs, "fc_units": fc_units,
                     "hidden": hidden, "lstm_layers": lstm_layers, "head_units": head_units,
                     "dropout": dropout}
        self.fc_in = nn.Linear(n_features, fc_units)
        self.lstm = nn.LSTM(fc_units, hidden, num_layers=lstm_layers, batch_first=True)
        self.dropout = nn.Dropout(dropout)
        self.head_mid = nn.Linear(hidden, head_units) if head_units else None
        self.head = nn.Linear(head_units or hidden, n_outputs)

    def forward(self, x: torch.Tensor, state=None):
        z = torch.relu(self.fc_in(x))
        z, state = self.lstm(z, state)
        z = self.dropout(z)
        if self.head_mid is not None:
            z = torch.relu(self.head_mid(z))
        return self.head(z)

    def numpy_weights(self) -> dict[str, np.ndarray]:
        """The weights in the layout of predictor_core.weight_shapes (float32)."""
        sd = {k: v.detach().cpu().float().numpy() for k, v in self.state_dict().items()}
        out = {"fc_in.weight": sd["fc_in.weight"], "fc_in.bias": sd["fc_in.bias"],
               "head.weight": sd["head.weight"], "head.bias": sd["head.bias"]}
        for i in range(self.args["lstm_layers"]):
            out[f"lstm{i}.weight_ih"] = sd[f"lstm.weight_ih_l{i}"]
            out[f"lstm{i}.weight_hh"] = sd[f"lstm.weight_hh_l{i}"]
            out[f"lstm{i}.bias"] = sd[f"lstm.bias_ih_l{i}"] + sd[f"lstm.bias_hh_l{i}"]
        if self.head_mid is not None:
            out["head_mid.weight"] = sd["head_mid.weight"]
            out["head_mid.bias"] = sd["head_mid.bias"]
        return out


class AnnModel(nn.Module):
    """Feedforward: the flattened last ``ann_history`` frames → H normalised targets.

    Applied to sequences it slides over time: (N, T, F) → (N, T, H), frames before the
    sequence start padded with the first frame (what a streaming ANN would see).
    """

    architecture = "ann"

    def __init__(self, n_features: int, n_outputs: int, ann_history: int = 10,
                 hidden_layers: int = 5, units: int = 200, dropout: float = 0.1):
        super().__init__()
        self.args = {"n_features": n_features, "n_outputs": n_outputs,
                     "ann_history": ann_history, "hidden_layers": hidden_layers,
                     "units": units, "dropout": dropout}
        layers: list[nn.Module] = []
        width = n_features * ann_history
        for _ in range(hidden_layers):
            layers += [nn.Linear(width, units), nn.ReLU(), nn.Dropout(dropout)]
            width = units
        layers.append(nn.Linear(width, n_outputs))
        self.net = nn.Sequential(*layers)

    def forward(self, x: torch.Tensor, state=None):
        k = self.args["ann_history"]
        if k > 1:
            pad = x[:, :1].expand(-1, k - 1, -1)
            xp = torch.cat([pad, x], dim=1)  # (N, T+k-1, F)
            windows = xp.unfold(1, k, 1)  # (N, T, F, k), last axis oldest → newest
            flat = windows.permute(0, 1, 3, 2).reshape(x.shape[0], x.shape[1], -1)
        else:
            flat = x
        return self.net(flat)


MODEL_CLASSES = {"lstm": LstmModel, "ann": AnnModel}


def build_model(architecture: str, args: dict) -> nn.Module:
    """Rebuild a model from a checkpoint's ``architecture`` and ``args``."""
    cls = MODEL_CLASSES[architecture]
    return cls(**args)
