"""One-off diagnostic (#13): one gradient step of the fine-tuning critic ensemble (2 critics,
3 x 256, with and without layer norm) in fp32 and under bf16 autocast, batch 384 (256 + 128
demonstration rows, as in push_awr_anchored), one torch thread; best of 5 blocks of 50 steps,
twice per setting. Usage: python ensemble_precision.py"""

import time

import torch

from anthro_stack.rl.networks import CriticEnsemble

BATCH, INPUT, ACTION = 384, 30, 4  # AnthroPush-v0: 27-D observation + 3-D goal; 4-D action


def best_ms(fn: object, number: int = 50, repeat: int = 5) -> float:
    for _ in range(10):
        fn()  # type: ignore[operator]
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        for _ in range(number):
            fn()  # type: ignore[operator]
        times.append((time.perf_counter() - t) / number)
    return min(times) * 1e3


def main() -> None:
    torch.set_num_threads(1)
    x, a = torch.randn(BATCH, INPUT), torch.rand(BATCH, ACTION)
    for layer_norm in (True, False):
        critic = CriticEnsemble(2, INPUT, ACTION, 256, 3, layer_norm)
        opt = torch.optim.Adam(critic.parameters(), fused=True)

        def step(bf16: bool, critic: CriticEnsemble = critic, opt: torch.optim.Adam = opt) -> None:
            with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
                loss = critic(x, a).pow(2).mean()
            opt.zero_grad()
            loss.backward()
            opt.step()

        for _ in range(2):
            fp32, bf16 = best_ms(lambda: step(False)), best_ms(lambda: step(True))
            print(f"layer norm {layer_norm}: fp32 {fp32:.2f} ms, bf16 {bf16:.2f} ms")


if __name__ == "__main__":
    main()
