"""grainflow.reduce"""
