"""grainflow.plots"""
