"""grainflow.scenes"""
