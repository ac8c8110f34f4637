"""hipexo.twin"""
