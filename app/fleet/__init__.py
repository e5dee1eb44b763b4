"""The fifth level of control: several robots and one coordinator, over MQTT 5 (Mosquitto).

- contract.py: the topics and their JSON payloads (versioned, checked on receipt)
- broker.py:   a local Mosquitto with passwords and an ACL (`bwi fleet up`)
- link.py:     one member's connection: last will, subscriptions, checked messages
"""
