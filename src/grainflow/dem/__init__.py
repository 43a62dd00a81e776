"""grainflow.dem"""
