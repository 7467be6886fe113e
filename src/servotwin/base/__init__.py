"""What every stage stands on: numbers and units at the edges, files written whole,
records read, memory budgets, interrupts, plots and summaries. Imports nothing of
servotwin above it but its errors."""
