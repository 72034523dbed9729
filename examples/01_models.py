"""Load the embedded models, apply an override, and print a few derived values.

Run: ``python examples/01_models.py``
"""

from flexpkm.models import load_model

mmt = load_model("mmt")
print(f"mMT link mass        {mmt.link_mass * 1e3:.2f} g")
print(f"mMT mass ratio r     {mmt.mass_ratio:.3f}")

longer = load_model("mmt", ["link.length=0.30"])
print(f"longer link mass     {longer.link_mass * 1e3:.2f} g")

smart = load_model("smartlink")
print(f"smart link: {len(smart.pzt)} PZT pairs, tip mass {smart.tip.mass * 1e3:.1f} g")
