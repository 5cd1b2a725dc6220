from __future__ import annotations

import torch

# tiny tensors: one intra-op thread is fastest and keeps the suite's timing stable on a shared machine
torch.set_num_threads(1)
