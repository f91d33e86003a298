"""What a run is driven by: scenarios (TetherCage and coupled), ship-motion inputs and signals."""
