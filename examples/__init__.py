"""The example wing files, installed with flapwing as the data package ``flapwing.examples``
(read through flapwing.modal.wingfile.examples.example_wing_file)."""
