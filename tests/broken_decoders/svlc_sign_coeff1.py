"""Broken: the sign of hybrid coefficient index 1 is inverted (svlc sign bit read the wrong way)."""
from _harness import run


def patch():
    from mbmc.decoder import segments
    original_models = segments._Models
    original_svlc = segments.decode_svlc
    current = {}

    class Models(original_models):
        def __init__(self, *a, **k):
            super().__init__(*a, **k)
            current["coeff1"] = self.coeff[1] if len(self.coeff) > 1 else None

    def decode_svlc(dec, model):
        value = original_svlc(dec, model)
        return -value if model is current.get("coeff1") else value
    segments._Models = Models
    segments.decode_svlc = decode_svlc


if __name__ == "__main__":
    run(patch)
