"""The block library, in folders that mirror the block reference's libraries."""
