# The ham tin (object 3, line 8) pokes into the salt box (object 1).
table_size_m: [1.2, 0.8]
objects:
  - class: salt_box
    position_m: [0.0, 0.0, 0.07]
  - class: tea_green
    position_m: [0.3, 0.0, 0.0375]
  - class: ham_tin
    position_m: [0.07, 0.0, 0.02]
