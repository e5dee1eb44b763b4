"""The example missions that ship with bwibots (`bwi examples` lists them; `bwi run NAME` runs one).

A package only so that the mission files install with the distribution, beside trees/.
"""
