#version 460
// Shadow map pass for the hard and PCF filters: depth only, written by the fixed function.
void main() {
}
