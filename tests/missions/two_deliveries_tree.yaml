tree: two_deliveries
doc: Hand over two items to two people, in whatever order the planner likes.
root:
  sequence:
    children:
      - execute_plan: {goal: "served(alice,coffee) and served(bob,book)"}
      - stop: {}
