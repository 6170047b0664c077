// eulerlab template (Go): a program that speaks eulerlab's line protocol on stdin/stdout.
//
// It implements the sequence {{SEQ}} ({{KIND}}): {{FORMULA}}, angles in radians.
// Fill in compose and decompose in the marked region below; everything else is the protocol.
//
//	build:  go build -o eulerlab-adapter .
//	check:  eulerlab check exec:'./eulerlab-adapter' --seq {{SEQ}}
//
// Protocol (one request line in, one response line out, flushed):
//
//	compose <seq> <n> a11 a12 a13 a21 ...     n rows of 3 angles
//	decompose <seq> <n> r11 r12 ... r33 ...   n rows of 9 entries, row-major
//	-> ok <n> <row> <row> ...                 a row: its numbers, or one token "!message"
//
// Numbers are shortest round-trip decimals, or NaN, Infinity, -Infinity.
//
// Return an error (refuse("...")) to refuse a row (bad input: NaN, a reflection, ...): eulerlab
// counts a refusal as the right answer to bad input (a ValueError) and as a failure on valid input.
// A panic is a bug: it ends the program, which eulerlab reports as a crash on that row.
package main

import (
	"bufio"
	"errors"
	"fmt"
	"io"
	"math"
	"os"
	"strconv"
	"strings"
)

// Angles are the three angles of the sequence, in argument order (radians).
type Angles = [3]float64

// Matrix is a rotation matrix, row-major: r[3*i+j] is R_ij.
type Matrix = [9]float64

// refuse makes the error that refuses a row with this message.
func refuse(message string) error {
	return errors.New(message)
}

// ==== eulerlab: your implementation below ====
// compose: 3 angles of {{SEQ}} in argument order (radians) -> R, row-major.
// decompose: R, row-major -> 3 angles (canonical box: {{RANGES}}).
func compose(a Angles) (Matrix, error) {
	return Matrix{}, refuse("not implemented")
}

func decompose(r Matrix) (Angles, error) {
	return Angles{}, refuse("not implemented")
}

// ==== eulerlab: end of your implementation ====

const seqImplemented = "{{SEQ}}"

func putNumber(out *strings.Builder, x float64) {
	switch {
	case math.IsNaN(x):
		out.WriteString("NaN")
	case math.IsInf(x, 1):
		out.WriteString("Infinity")
	case math.IsInf(x, -1):
		out.WriteString("-Infinity")
	default:
		out.WriteString(strconv.FormatFloat(x, 'g', -1, 64)) // the shortest text that reads back as x
	}
}

func parseNumber(tok string) (float64, bool) {
	x, err := strconv.ParseFloat(tok, 64) // reads NaN, Infinity, -Infinity too
	return x, err == nil
}

func putRefusal(out *strings.Builder, message string) {
	if message == "" {
		message = "refused"
	}
	out.WriteByte('!')
	out.WriteString(strings.Join(strings.Fields(message), "_"))
}

// answer is the response to one request line ("error ..." for a malformed request).
func answer(line string) string {
	toks := strings.Fields(line)
	if len(toks) < 3 || (toks[0] != "compose" && toks[0] != "decompose") {
		return "error expected 'compose|decompose <seq> <n> values...'"
	}
	isCompose := toks[0] == "compose"
	seq := toks[1]
	width := 9
	if isCompose {
		width = len(seq)
	}
	n, err := strconv.Atoi(toks[2])
	if err != nil || n < 0 || len(toks) != 3+n*width {
		return fmt.Sprintf("error expected <n> and then n rows of %d numbers", width)
	}
	var out strings.Builder
	out.Grow(24 * len(toks))
	out.WriteString("ok " + strconv.Itoa(n))
	for row := 0; row < n; row++ {
		out.WriteByte(' ')
		values := make([]float64, width)
		parsed := true
		for k := range values {
			var ok bool
			values[k], ok = parseNumber(toks[3+row*width+k])
			parsed = parsed && ok
		}
		if !parsed {
			putRefusal(&out, "unreadable number")
			continue
		}
		if seq != seqImplemented {
			putRefusal(&out, "this program implements "+seqImplemented+", not "+seq)
			continue
		}
		var result []float64
		if isCompose {
			var a Angles
			copy(a[:], values)
			var m Matrix
			m, err = compose(a)
			result = m[:]
		} else {
			var r Matrix
			copy(r[:], values)
			var a Angles
			a, err = decompose(r)
			result = a[:]
		}
		if err != nil {
			putRefusal(&out, err.Error())
			continue
		}
		for k, x := range result {
			if k > 0 {
				out.WriteByte(' ')
			}
			putNumber(&out, x)
		}
	}
	return out.String()
}

func main() {
	in := bufio.NewReaderSize(os.Stdin, 1<<20)
	out := bufio.NewWriterSize(os.Stdout, 1<<20)
	fmt.Fprintf(out, "hello eulerlab-protocol 1 name=eulerlab-go-template version=0.1.0 conventions=%s "+
		"ops=compose,decompose degrees=0 batch=0\n", seqImplemented)
	out.Flush()
	for {
		line, err := in.ReadString('\n')
		if strings.TrimSpace(line) != "" {
			out.WriteString(answer(line))
			out.WriteByte('\n')
			out.Flush() // eulerlab waits for each line
		}
		if err == io.EOF {
			return
		}
		if err != nil {
			fmt.Fprintln(os.Stderr, "eulerlab adapter: reading stdin:", err)
			os.Exit(1)
		}
	}
}
