# A closed range of doubles; step 0: any value in it.
float64 from_value
float64 to_value
float64 step
