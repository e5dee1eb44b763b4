"""The reusable trees that ship with bwibots (the example missions and your own use them by path).

A package only so that the tree files install with the distribution, beside missions/.
"""
