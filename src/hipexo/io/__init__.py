"""hipexo.io"""
