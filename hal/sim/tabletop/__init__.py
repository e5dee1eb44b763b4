"""The arm at a table: the things it explores, the physics of its behaviours, and what it senses of them."""
