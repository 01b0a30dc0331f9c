"""Policy files: safetensors + metadata, ONNX and TorchScript export with a parity check."""
